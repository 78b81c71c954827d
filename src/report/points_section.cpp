// The report's points: the uncertainty at the cube's centre and corners (PointSummary).
#include <optional>

#include "report/sections.hpp"
#include "app/options.hpp"
#include "app/point.hpp"
#include "io/output.hpp"

namespace tricept::app::report_sections {

namespace {

PointSummary point_summary(const Config& config, const Eigen::Vector3d& Q) {
  PointOptions o;
  o.point = Q;
  return compute(config, o);
}

}  // namespace

Section points_section(const Config& config) {
  const Cube& cube = require_cube(config, "report");
  Section s;
  html::Table t{"At the cube's centre and corners: standard uncertainties u, the largest one sqrt(lambda_max(U_y)) and the "
                "95 % coverage ellipsoid's semi-axes [um]; U = 2 u",
                {"point", "Q [mm]", "u(Qx)", "u(Qy)", "u(Qz)", "U(Qx)", "U(Qy)", "U(Qz)", "sqrt(&lambda;<sub>max</sub>)",
                 "ellipsoid semi-axes", "&kappa;"},
                {}};
  std::vector<std::pair<std::string, Eigen::Vector3d>> points = {{"centre", cube.center}};
  for (int k = 0; k < 8; ++k)
    points.emplace_back(format("corner %c%c%c", k & 1 ? '+' : '-', k & 2 ? '+' : '-', k & 4 ? '+' : '-'), cube.corner(k));
  double worst = 0.0;
  std::string worst_name;
  std::string centre_covariance;
  for (std::size_t p = 0; p < points.size(); ++p) {
    const auto& [name, Q] = points[p];
    std::optional<PointSummary> d;
    try {
      d = point_summary(config, Q);
    } catch (const KinematicsError& e) {
      t.rows.push_back({escape(name), escape(format("(%.3f, %.3f, %.3f)", Q[0], Q[1], Q[2])), "<span class=\"fail\">" + escape(e.what()) + "</span>"});
      continue;
    }
    const std::string key = "point-" + std::to_string(p);
    const Eigen::Vector3d& u = d->standard_uncertainty;
    const Eigen::Vector3d U = d->coverage_factor * u;
    const std::array<double, 3>& axes = d->ellipsoid.semi_axes;
    const double lam = d->ellipsoid.largest_standard_uncertainty;
    if (lam > worst) worst = lam, worst_name = name;
    if (p == 0) {
      html::Table U_y{"U<sub>y</sub> at the centre [mm<sup>2</sup>] (eq. 21)", {"", "Qx", "Qy", "Qz"}, {}};
      for (int i = 0; i < 3; ++i)
        U_y.rows.push_back({kAxisNames[i], cell(format("point-0-U%d0", i), e4(d->covariance(i, 0))),
                            cell(format("point-0-U%d1", i), e4(d->covariance(i, 1))),
                            cell(format("point-0-U%d2", i), e4(d->covariance(i, 2)))});
      centre_covariance = html::table(U_y);
    }
    t.rows.push_back({escape(name), point_text(to_json_vector(d->point)), cell(key + "-u0", um(u[0])), cell(key + "-u1", um(u[1])),
                      cell(key + "-u2", um(u[2])), um(U[0]), um(U[1]), um(U[2]), cell(key + "-lam", um(lam)),
                      um(axes[0]) + ", " + um(axes[1]) + ", " + um(axes[2]), num(d->condition_number, "%.3g")});
  }
  s.reading = worst > 0.0 ? format("Of these nine points the %s is positioned least precisely: sqrt(lambda_max) = %.4f um.",
                                   worst_name.c_str(), 1e3 * worst)
                          : "No point of the cube has a result.";
  s.body = html::table(t) + centre_covariance;
  return s;
}

}  // namespace tricept::app::report_sections
