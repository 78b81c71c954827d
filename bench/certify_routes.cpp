// Certified bounds by route (issue 18): the paper's model in closed form (eq. 20) and through the
// full model's general route (the autodiff IFT over intervals), and data/tricept-full.yaml's kind
// of model: boxes and seconds for each tolerance. A plain program (one run of each is long):
//   build/bench/tricept_certify_routes [tolerance ...]      (default 0.1 0.01)
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "tricept/analysis.hpp"
#include "tricept/model/paper.hpp"

using namespace tricept;

int main(int argc, char** argv) {
  std::vector<double> tolerances;
  for (int i = 1; i < argc; ++i) tolerances.push_back(std::atof(argv[i]));
  if (tolerances.empty()) tolerances = {0.1, 0.01};
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  const ErrorModel general = paper_error_model(d, paper_input_covariance());
  std::printf("%-28s %8s %10s %9s %12s %12s\n", "route", "tol", "boxes", "seconds", "sqrt(l) bound", "attained");
  for (double tol : tolerances) {
    CertifyOptions o;
    o.tolerance = tol;
    const CertifyResult a = certify_cube(d, paper_input_covariance(), cube, o);
    std::printf("%-28s %8g %10ld %9.2f %12.9f %12.9f\n", "paper, closed form", tol, a.boxes, a.seconds,
                a.largest_uncertainty.bound, a.largest_uncertainty.attained);
    const CertifyResult b = certify_cube(general, cube, o);
    std::printf("%-28s %8g %10ld %9.2f %12.9f %12.9f %s\n", "paper, general route", tol, b.boxes, b.seconds,
                b.largest_uncertainty.bound, b.largest_uncertainty.attained, b.status == Status::ok ? "" : "(not ok)");
    std::fflush(stdout);
  }
  return 0;
}
