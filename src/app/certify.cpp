// tricept-unc certify: certified bounds of U_y over the config's cube by interval branch and
// bound, with the premises (reach, no singular pose, rods in stroke) proved on the whole cube.
#include <chrono>

#include "app/certify.hpp"
#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "io/interrupt.hpp"
#include "tricept/certify/certify.hpp"
#include "tricept/workspace/inscribed_cube.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept::app {
namespace {

const char* const kElement[6] = {"Qx,Qx", "Qx,Qy", "Qx,Qz", "Qy,Qy", "Qy,Qz", "Qz,Qz"};

nlohmann::ordered_json bound_json(const CertifiedBound& b) {
  return {{"bound", b.bound}, {"attained", b.attained}, {"at", to_json_vector(b.where)}, {"gap", b.gap},
          {"boxes", b.boxes}, {"converged", b.converged}};
}

CertifySummary compute_certify(const Config& config, const CertifyAnalysisOptions& o) {
  // The paper's five inputs on its joint angles: the closed-form eq. (20), fast. Any other
  // model: the implicit function theorem of the full model over intervals (dQ/dtheta written
  // out, `full_sensitivity_explicit` with the rotation's identities), slower per box, its
  // enclosures within about 1.5 times the closed form's (docs/methods.md, "Certified bounds").
  CertifySummary out;
  out.config_source = config.source;
  out.cube = *config.cube;
  out.tolerance = o.tolerance;
  out.coverage_factor = o.coverage_factor;
  out.spec_um = o.spec_um;
  out.stroke_min = config.model.geometry.stroke_min;
  out.stroke_max = config.model.geometry.stroke_max;
  const std::optional<CircularDesign> closed_form = closed_form_design(config);
  out.closed_form = closed_form.has_value();
  const Cube& cube = *config.cube;
  CertifyOptions options;
  options.tolerance = o.tolerance;
  options.threads = o.threads;
  options.cancel = cancel_flag(o.cancel);
  // Progress on a terminal: boxes so far and the largest gap still open, against the target.
  ProgressBar bar("certify:");
  if (bar.active())
    options.progress = [&bar, &o](long boxes, double gap) {
      bar.show(format("%ld boxes, largest open gap %.3g of its range (target %g)", boxes, gap, o.tolerance));
    };
  out.r = closed_form ? certify_cube(*closed_form, config.U_x, cube, options) : certify_cube(config.model, cube, options);
  const CertifyResult& r = out.r;
  bar.finish();
  throw_if_cancelled(o.cancel);
  const std::string where = format("certify: cube centre (%g, %g, %g) mm, side %g mm", cube.center[0], cube.center[1],
                                   cube.center[2], cube.side);
  if (r.status == Status::singular) {
    const PremiseCertificate& p = r.premises;
    throw KinematicsError(where + format(": %s %s at Q = (%.3f, %.3f, %.3f) mm", p.what.c_str(),
                                         p.violated ? "fails" : "could not be certified", p.where[0], p.where[1], p.where[2]));
  }
  require_status(r.status, where);
  if (!r.in_stroke) {
    // The library's stroke margin, over the certified rod ranges: which rod leaves the stroke.
    RodRanges certified;
    for (std::size_t i = 0; i < 3; ++i) {
      certified.min[i] = r.rod_min[i].bound;
      certified.max[i] = r.rod_max[i].bound;
    }
    int rod = 0;
    stroke_margin(config.model.geometry, certified, &rod);
    throw KinematicsError(where + format(": the stroke [%g, %g] mm is not certified on the cube: rod %s's certified range "
                                         "[%.6f, %.6f] mm leaves it", config.model.geometry.stroke_min,
                                         config.model.geometry.stroke_max, kRodNames[rod], r.rod_min[static_cast<std::size_t>(rod)].bound,
                                         r.rod_max[static_cast<std::size_t>(rod)].bound));
  }
  Eigen::Matrix3d &lower = out.lower, &upper = out.upper, &attained_min = out.attained_min, &attained_max = out.attained_max;
  for (int e = 0; e < 6; ++e) {
    const auto [k, l] = kUyElements[e];
    lower(k, l) = lower(l, k) = r.min[static_cast<std::size_t>(e)].bound;
    upper(k, l) = upper(l, k) = r.max[static_cast<std::size_t>(e)].bound;
    attained_min(k, l) = attained_min(l, k) = r.min[static_cast<std::size_t>(e)].attained;
    attained_max(k, l) = attained_max(l, k) = r.max[static_cast<std::size_t>(e)].attained;
  }
  out.converged = r.largest_uncertainty.converged;
  for (int e = 0; e < 6; ++e) out.converged = out.converged && r.min[static_cast<std::size_t>(e)].converged && r.max[static_cast<std::size_t>(e)].converged;
  // U = k sqrt(lambda_max) [um]: certified at most k * bound; k * attained reached at a point.
  out.U_bound = 1e3 * o.coverage_factor * r.largest_uncertainty.bound;
  out.U_attained = 1e3 * o.coverage_factor * r.largest_uncertainty.attained;
  out.verdict = o.spec_um <= 0.0                 ? ""
                : out.U_bound <= o.spec_um     ? "pass"
                : out.U_attained > o.spec_um   ? "fail"
                                               : "undecided";
  return out;
}

}  // namespace

nlohmann::ordered_json to_json(const CertifySummary& s) {
  const CertifyResult& r = s.r;
  const Cube& cube = s.cube;
  const bool closed_form = s.closed_form;
  const double k = s.coverage_factor, U_bound = s.U_bound, U_attained = s.U_attained;
  const char* verdict = s.verdict;
  nlohmann::ordered_json j;
  j["command"] = "certify";
  j["config"] = s.config_source;
  j["status"] = s.converged ? "ok" : "not_converged";
  j["cube"] = {{"center", to_json_vector(cube.center)}, {"side", cube.side}};
  j["tolerance"] = s.tolerance;
  j["route"] = closed_form ? "closed form (eq. 20)" : "implicit function theorem of the full model";
  j["lower"] = to_json(s.lower);
  j["upper"] = to_json(s.upper);
  j["min"] = to_json(s.attained_min);
  j["max"] = to_json(s.attained_max);
  nlohmann::ordered_json elems = nlohmann::ordered_json::array();
  for (int e = 0; e < 6; ++e)
    elems.push_back({{"element", kElement[e]}, {"min", bound_json(r.min[static_cast<std::size_t>(e)])},
                     {"max", bound_json(r.max[static_cast<std::size_t>(e)])}});
  j["elements"] = elems;
  j["largest_standard_uncertainty"] = bound_json(r.largest_uncertainty);
  j["expanded_uncertainty_um"] = {{"k", k}, {"bound", U_bound}, {"attained", U_attained}};
  if (s.spec_um > 0.0)
    j["spec"] = {{"criterion", "U = k sqrt(lambda_max(U_y)) over the cube, proved"}, {"limit_um", s.spec_um}, {"verdict", verdict}};
  nlohmann::ordered_json rods = nlohmann::ordered_json::array();
  for (int i = 0; i < 3; ++i)
    rods.push_back({{"rod", kRodNames[i]}, {"min", bound_json(r.rod_min[static_cast<std::size_t>(i)])},
                    {"max", bound_json(r.rod_max[static_cast<std::size_t>(i)])}});
  j["premises"] = {{"inverse_kinematics_defined", true}, {"no_singular_pose", true}, {"rods_in_stroke", r.in_stroke},
                   {"stroke", {s.stroke_min, s.stroke_max}},
                   {"rods", rods}, {"boxes", r.premises.boxes}};
  j["boxes"] = r.boxes;
  j["seconds"] = r.seconds;
  j["boxes_per_second"] = r.seconds > 0 ? static_cast<double>(r.boxes) / r.seconds : 0.0;
  j["units"] = {{"covariance", "mm^2"}, {"length", "mm"}, {"largest_standard_uncertainty", "mm"}};
  return j;
}

std::string to_text(const CertifySummary& s) {
  const CertifyResult& r = s.r;
  const Cube& cube = s.cube;
  const bool closed_form = s.closed_form;
  const double k = s.coverage_factor, U_bound = s.U_bound, U_attained = s.U_attained;
  const char* verdict = s.verdict;
  std::string t = format("Certified bounds of U_y over the cube centre (%g, %g, %g) mm, side %g mm, config %s\n",
                         cube.center[0], cube.center[1], cube.center[2], cube.side, s.config_source.c_str());
  t += closed_form ? "Route: the paper's closed form (eq. 20).\n" : "Route: the implicit function theorem of the full model.\n";
  t += "Interval branch and bound (outward-rounded intervals; natural, mean-value and second-order Taylor forms by\n"
       "autodiff over intervals);\n"
       "no point of the cube lies beyond a certified bound, and the attained value is reached at the point given.\n";
  t += closed_form ? "premises certified on the whole cube: inverse kinematics defined, det W_3x3 and det F nonzero "
                   : "premises certified on the whole cube: inverse kinematics defined, det J_f_pose nonzero ";
  t += format("(%ld boxes); rods in the stroke [%g, %g] mm:", r.premises.boxes, s.stroke_min, s.stroke_max);
  for (int i = 0; i < 3; ++i)
    t += format("  %s [%.3f, %.3f]", kRodNames[i], r.rod_min[static_cast<std::size_t>(i)].bound, r.rod_max[static_cast<std::size_t>(i)].bound);
  t += "\n\n";
  t += format("%-6s %-4s %14s %14s %11s %9s   %s\n", "U_y", "", "certified", "attained", "gap/range", "boxes", "attained at Q [mm]");
  for (int e = 0; e < 6; ++e) {
    const double range = r.max[static_cast<std::size_t>(e)].attained - r.min[static_cast<std::size_t>(e)].attained;
    for (int m = 0; m < 2; ++m) {
      const CertifiedBound& b = (m == 0 ? r.min : r.max)[static_cast<std::size_t>(e)];
      t += format("%-6s %-4s %14.6e %14.6e %11.2e %9ld   (%.3f, %.3f, %.3f)%s\n", m == 0 ? kElement[e] : "", m == 0 ? "min" : "max",
                  b.bound, b.attained, range > 0 ? b.gap / range : 0.0, b.boxes, b.where[0], b.where[1], b.where[2],
                  b.converged ? "" : "  NOT CONVERGED");
    }
  }
  const CertifiedBound& lam = r.largest_uncertainty;
  t += format("\nlargest standard uncertainty sqrt(lambda_max(U_y)) over the cube: at most %.6f um (certified), "
              "%.6f um attained at (%.3f, %.3f, %.3f) mm\n",
              1e3 * lam.bound, 1e3 * lam.attained, lam.where[0], lam.where[1], lam.where[2]);
  t += format("expanded uncertainty U = k sqrt(lambda_max) (k = %g): at most %.6f um (certified), %.6f um attained\n", k,
              U_bound, U_attained);
  if (s.spec_um > 0.0)
    t += std::string(verdict) == "pass"   ? format("specification U <= %g um over the cube: PASS, proved (U <= %.6f um everywhere)\n", s.spec_um, U_bound)
         : std::string(verdict) == "fail" ? format("specification U <= %g um over the cube: FAIL, proved (U = %.6f um at (%.3f, %.3f, %.3f) mm)\n",
                                                   s.spec_um, U_attained, lam.where[0], lam.where[1], lam.where[2])
                                          : format("specification U <= %g um over the cube: UNDECIDED (attained %.6f um, bound %.6f um; "
                                                   "a smaller --tol narrows the gap)\n", s.spec_um, U_attained, U_bound);
  t += format("%ld boxes in %.2f s (%.0f boxes/s), tolerance %g of each range\n", r.boxes, r.seconds,
              r.seconds > 0 ? static_cast<double>(r.boxes) / r.seconds : 0.0, s.tolerance);
  return t;
}

CertifySummary compute(const Config& config, const CertifyAnalysisOptions& o) {
  check_bounds("--tol", o.tolerance, bounds::certify_tolerance);
  check_bounds("--threads", o.threads, bounds::threads);
  check_bounds("--coverage-factor", o.coverage_factor, bounds::coverage_factor);
  check_bounds("--spec-um", o.spec_um, bounds::iso_spec);
  require_cube_in_workspace(config, "certify");
  return compute_certify(config, o);
}

Result certify(const Config& config, const CertifyAnalysisOptions& o) {
  const CertifySummary s = compute(config, o);
  Result result = rendered(s, o.json);
  if (o.spec_um > 0.0 && std::string(s.verdict) != "pass") {
    result.warnings.push_back(std::string(s.verdict) == "fail"
                                  ? format("certify: U = %.6f um attained exceeds the specification %g um", s.U_attained, o.spec_um)
                                  : format("certify: the specification %g um lies between the attained %.6f um and the certified "
                                           "bound %.6f um: not decided at --tol %g", o.spec_um, s.U_attained, s.U_bound, o.tolerance));
    return finish(result, kExitKinematics);
  }
  if (!s.converged) {
    result.warnings.push_back(format("certify: the box limit was reached before every gap met the tolerance"));
    return finish(result, kExitKinematics);
  }
  return finish(result, kExitOk);
}

}  // namespace tricept::app
