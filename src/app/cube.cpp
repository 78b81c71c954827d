// tricept-unc cube: the largest axis-aligned cube inside the stroke-limited workspace, or with
// --check, whether the config's cube lies inside it; with --certify, a proved upper bound on the
// largest cube's side.
#include <optional>

#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "io/interrupt.hpp"
#include "tricept/certify/cube_bound.hpp"
#include "tricept/workspace/inscribed_cube.hpp"

namespace tricept::app {
namespace {


nlohmann::ordered_json rods_json(const Geometry<double>& g, const RodRanges& r) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (int i = 0; i < 3; ++i)
    a.push_back({{"rod", kRodNames[i]},
                 {"min", r.min[i]},
                 {"min_at", to_json_vector(r.argmin[i])},
                 {"max", r.max[i]},
                 {"max_at", to_json_vector(r.argmax[i])},
                 {"margin", rod_stroke_margin(g, r, i)}});
  return a;
}

std::string rods_table(const Geometry<double>& g, const RodRanges& r) {
  std::string s = format("%-4s %14s %14s %12s   %s\n", "rod", "min [mm]", "max [mm]", "margin [mm]", "where (min; max) [mm]");
  for (int i = 0; i < 3; ++i)
    s += format("%-4s %14.6f %14.6f %12.6f   (%.3f, %.3f, %.3f); (%.3f, %.3f, %.3f)\n", kRodNames[i], r.min[i], r.max[i],
                rod_stroke_margin(g, r, i), r.argmin[i][0], r.argmin[i][1],
                r.argmin[i][2], r.argmax[i][0], r.argmax[i][1], r.argmax[i][2]);
  return s;
}


nlohmann::ordered_json joints_json(const Geometry<double>& g, const RodRanges& r) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  const double deg = kDegPerRad;
  for (std::size_t k = 0; k < 3; ++k)
    if (g.joint_limits.cos_max_tilt[k] > -2.0)
      a.push_back({{"joint", to_string(kJointKinds[k])},
                   {"max_tilt_deg", r.max_tilt[k] * deg},
                   {"max_at", to_json_vector(r.argmax_tilt[k])},
                   {"limit_deg", g.joint_limits.max_tilt[k] * deg},
                   {"margin_deg", (g.joint_limits.max_tilt[k] - r.max_tilt[k]) * deg}});
  return a;
}

std::string joints_table(const Geometry<double>& g, const RodRanges& r) {
  const double deg = kDegPerRad;
  std::string s = format("%-8s %14s %12s %13s   %s\n", "joint", "max tilt [deg]", "limit [deg]", "margin [deg]", "where [mm]");
  for (std::size_t k = 0; k < 3; ++k)
    if (g.joint_limits.cos_max_tilt[k] > -2.0)
      s += format("%-8s %14.6f %12.6g %13.6f   (%.3f, %.3f, %.3f)\n", to_string(kJointKinds[k]), r.max_tilt[k] * deg,
                  g.joint_limits.max_tilt[k] * deg, (g.joint_limits.max_tilt[k] - r.max_tilt[k]) * deg, r.argmax_tilt[k][0],
                  r.argmax_tilt[k][1], r.argmax_tilt[k][2]);
  return s;
}

}  // namespace

Result cube(const Config& config, const CubeOptions& o) {
  Result result;
  if (o.check && o.certify) throw UsageError("--check excludes --certify");
  check_bounds("--certify-tol", o.certify_tolerance, bounds::cube_certify_tolerance);
  check_bounds("--threads", o.threads, bounds::threads);
  const Geometry<double> g = config.model.geometry;
  Cube cube;
  RodRanges rods;
  double margin = 0.0;
  if (o.check) {
    require_cube(config, "cube --check");
    cube = *config.cube;
    rods = rod_ranges_over_cube(g, cube);
    require_status(rods.status, format("cube --check: a point of the cube centre (%g, %g, %g) mm, side %g mm",
                                       cube.center[0], cube.center[1], cube.center[2], cube.side));
    margin = stroke_margin(g, rods);
  } else {
    InscribedCubeOptions io;
    io.cancel = interrupt_flag();
    const InscribedCube r = largest_inscribed_cube(g, io);
    throw_if_interrupted();
    require_status(r.status, "cube: the rods at mid-stroke");
    cube = r.cube;
    rods = r.rods;
    margin = r.margin;
  }
  // --certify: the proof may meet a larger cube than the search's; it is then the one reported.
  std::optional<CubeBound> bound;
  if (o.certify) {
    CubeBoundOptions bo;
    bo.tolerance_mm = o.certify_tolerance;
    bo.threads = o.threads;
    bo.cancel = interrupt_flag();
    ProgressBar bar("cube --certify:");
    if (bar.active())
      bo.progress = [&bar](long boxes, double lo, double hi) {
        bar.show(format("%ld centre boxes, side in [%.6f, %.6f] mm", boxes, lo, hi));
      };
    bound = bound_largest_cube(g, cube, bo);
    bar.finish();
    throw_if_interrupted();
    // The proof knows the strokes alone: its bound holds under joint limits too (they only
    // shrink the workspace), a larger cube it met only where that cube keeps the limits.
    if (bound->side_attained > cube.side) {
      const RodRanges r = rod_ranges_over_cube(g, bound->attained);
      if (r.status == Status::ok && joint_margin(g, r) >= 0.0) {
        cube = bound->attained;
        rods = r;
        margin = stroke_margin(g, rods);
      }
    }
  }
  const bool limited = g.joint_limits.any();
  int joint_kind = 0;
  const double jmargin = joint_margin(g, rods, &joint_kind);
  const bool within_joints = !limited || jmargin >= 0.0;
  const bool inside = margin >= 0.0 && within_joints;
  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "cube";
    j["config"] = config.source;
    j["status"] = margin < 0.0 ? "out_of_stroke" : within_joints ? "ok" : "joint_limit";
    j["mode"] = o.check ? "check" : "largest";
    j["cube"] = {{"center", to_json_vector(cube.center)}, {"side", cube.side}};
    j["inside_workspace"] = inside;
    j["margin"] = margin;
    j["stroke"] = {config.model.geometry.stroke_min, config.model.geometry.stroke_max};
    // A calibrated machine's controller commands other lengths than the joint-to-joint ones: its
    // joint limits are the commanded lengths at the stroke's ends, per rod.
    if (has_rod_calibration(g)) {
      const Eigen::Vector3d lo = commanded_of_joint_lengths(g, Eigen::Vector3d(Eigen::Vector3d::Constant(g.stroke_min)));
      const Eigen::Vector3d hi = commanded_of_joint_lengths(g, Eigen::Vector3d(Eigen::Vector3d::Constant(g.stroke_max)));
      j["commanded_stroke"] = {{lo[0], hi[0]}, {lo[1], hi[1]}, {lo[2], hi[2]}};
    }
    j["rods"] = rods_json(g, rods);
    if (limited) {
      j["joints"] = joints_json(g, rods);
      j["joint_margin_deg"] = jmargin * kDegPerRad;
    }
    if (bound)
      j["certified"] = {{"side_upper_bound", bound->side_upper}, {"side_attained", bound->side_attained},
                        {"gap", bound->side_upper - bound->side_attained}, {"tolerance", o.certify_tolerance},
                        {"converged", bound->converged}, {"boxes", bound->boxes}, {"sides_tried", bound->attempts},
                        {"seconds", bound->seconds}};
    result.document = j;
  } else {
    std::string s = o.check ? format("The config's cube, centre (%g, %g, %g) mm, side %g mm, config %s\n", cube.center[0],
                                     cube.center[1], cube.center[2], cube.side, config.source.c_str())
                            : format("The largest axis-aligned cube found inside the %s workspace "
                                     "(stroke [%g, %g] mm), config %s\ncentre (%.6f, %.6f, %.6f) mm, side %.6f mm\n",
                                     limited ? "stroke- and joint-limited" : "stroke-limited",
                                     config.model.geometry.stroke_min, config.model.geometry.stroke_max, config.source.c_str(),
                                     cube.center[0], cube.center[1], cube.center[2], cube.side);
    s += "rod lengths over the cube:\n" + rods_table(g, rods);
    if (limited) s += "joint tilts over the cube (machine.joint_limits):\n" + joints_table(g, rods);
    if (margin < 0.0) s += format("OUTSIDE the workspace: a rod leaves its stroke by %.6f mm\n", -margin);
    else if (!within_joints)
      s += format("OUTSIDE the workspace: %s %.6f deg beyond its limit\n", joint_tilts_phrase(kJointKinds[joint_kind]),
                  -jmargin * kDegPerRad);
    else if (limited)
      s += format("inside the workspace: worst margin %.6f mm, joints %.6f deg\n", margin, jmargin * kDegPerRad);
    else s += format("inside the workspace: worst margin %.6f mm\n", margin);
    if (bound)
      s += format("certified: no axis-aligned cube of a side above %.6f mm lies inside the workspace (side attained %.6f mm, "
                  "gap %.6f mm; %ld centre boxes, %d sides tried, %.2f s)%s\n",
                  bound->side_upper, bound->side_attained, bound->side_upper - bound->side_attained, bound->boxes, bound->attempts,
                  bound->seconds, bound->converged ? "" : " NOT CONVERGED");
    if (bound && limited)
      s += "  (the proof bounds the stroke-limited workspace; the joint limits only shrink it, so the bound holds, "
           "but the gap is to the cube found within the joint limits)\n";
    result.text += (s);
  }
  if (bound && !bound->converged) {
    result.warnings.push_back(format("cube --certify: the box limit was reached before the gap met --certify-tol"));
    return finish(result, kExitKinematics);
  }
  if (margin < 0.0) {
    result.warnings.push_back(format("cube --check: the cube leaves the workspace by %.6f mm", -margin));
    return finish(result, kExitKinematics);
  }
  if (!within_joints) {
    result.warnings.push_back(format("cube --check: the cube leaves the joint limits: %s up to %.6f deg, "
                                     "%.6f deg beyond machine.joint_limits.%s, at (%.3f, %.3f, %.3f) mm",
                                     joint_tilts_phrase(kJointKinds[joint_kind]), rods.max_tilt[static_cast<std::size_t>(joint_kind)] * kDegPerRad,
                                     -jmargin * kDegPerRad, to_string(kJointKinds[joint_kind]),
                                     rods.argmax_tilt[static_cast<std::size_t>(joint_kind)][0],
                                     rods.argmax_tilt[static_cast<std::size_t>(joint_kind)][1],
                                     rods.argmax_tilt[static_cast<std::size_t>(joint_kind)][2]));
    return finish(result, kExitKinematics);
  }
  return finish(result, kExitOk);
}

}  // namespace tricept::app
