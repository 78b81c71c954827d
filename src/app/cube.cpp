// tricept-unc cube: the largest axis-aligned cube inside the stroke-limited workspace, or with
// --check, whether the config's cube lies inside it; with --certify, a proved upper bound on the
// largest cube's side.
#include <optional>

#include "app/cube.hpp"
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

CubeSummary compute_cube(const Config& config, const CubeOptions& o) {
  const Geometry<double>& g = config.model.geometry;
  CubeSummary s;
  s.config_source = config.source;
  s.check = o.check;
  s.certify_tolerance = o.certify_tolerance;
  s.geometry = g;
  if (o.check) {
    require_cube(config, "cube --check");
    s.cube = *config.cube;
    s.rods = rod_ranges_over_cube(g, s.cube);
    require_status(s.rods.status, format("cube --check: a point of the cube centre (%g, %g, %g) mm, side %g mm", s.cube.center[0],
                                         s.cube.center[1], s.cube.center[2], s.cube.side));
    s.margin = stroke_margin(g, s.rods);
  } else {
    InscribedCubeOptions io;
    io.cancel = cancel_flag(o.cancel);
    const InscribedCube r = largest_inscribed_cube(g, io);
    throw_if_cancelled(o.cancel);
    require_status(r.status, "cube: the rods at mid-stroke");
    s.cube = r.cube;
    s.rods = r.rods;
    s.margin = r.margin;
  }
  // --certify: the proof may meet a larger cube than the search's; it is then the one reported.
  if (o.certify) {
    CubeBoundOptions bo;
    bo.tolerance_mm = o.certify_tolerance;
    bo.threads = o.threads;
    bo.cancel = cancel_flag(o.cancel);
    ProgressBar bar("cube --certify:");
    if (bar.active())
      bo.progress = [&bar](long boxes, double lo, double hi) {
        bar.show(format("%ld centre boxes, side in [%.6f, %.6f] mm", boxes, lo, hi));
      };
    s.bound = bound_largest_cube(g, s.cube, bo);
    bar.finish();
    throw_if_cancelled(o.cancel);
    // The proof knows the strokes alone: its bound holds under joint limits too (they only
    // shrink the workspace), a larger cube it met only where that cube keeps the limits.
    if (s.bound->side_attained > s.cube.side) {
      const RodRanges r = rod_ranges_over_cube(g, s.bound->attained);
      if (r.status == Status::ok && joint_margin(g, r) >= 0.0) {
        s.cube = s.bound->attained;
        s.rods = r;
        s.margin = stroke_margin(g, s.rods);
      }
    }
  }
  s.limited = g.joint_limits.any();
  s.joint_margin = joint_margin(g, s.rods, &s.joint_kind);
  s.within_joints = !s.limited || s.joint_margin >= 0.0;
  return s;
}

}  // namespace

nlohmann::ordered_json to_json(const CubeSummary& s) {
  const Geometry<double>& g = s.geometry;
  nlohmann::ordered_json j;
  j["command"] = "cube";
  j["config"] = s.config_source;
  j["status"] = s.margin < 0.0 ? "out_of_stroke" : s.within_joints ? "ok" : "joint_limit";
  j["mode"] = s.check ? "check" : "largest";
  j["cube"] = {{"center", to_json_vector(s.cube.center)}, {"side", s.cube.side}};
  j["inside_workspace"] = s.inside();
  j["margin"] = s.margin;
  j["stroke"] = {g.stroke_min, g.stroke_max};
  // A calibrated machine's controller commands other lengths than the joint-to-joint ones: its
  // joint limits are the commanded lengths at the stroke's ends, per rod.
  if (has_rod_calibration(g)) {
    const Eigen::Vector3d lo = commanded_of_joint_lengths(g, Eigen::Vector3d(Eigen::Vector3d::Constant(g.stroke_min)));
    const Eigen::Vector3d hi = commanded_of_joint_lengths(g, Eigen::Vector3d(Eigen::Vector3d::Constant(g.stroke_max)));
    j["commanded_stroke"] = {{lo[0], hi[0]}, {lo[1], hi[1]}, {lo[2], hi[2]}};
  }
  j["rods"] = rods_json(g, s.rods);
  if (s.limited) {
    j["joints"] = joints_json(g, s.rods);
    j["joint_margin_deg"] = s.joint_margin * kDegPerRad;
  }
  if (s.bound)
    j["certified"] = {{"side_upper_bound", s.bound->side_upper}, {"side_attained", s.bound->side_attained},
                      {"gap", s.bound->side_upper - s.bound->side_attained}, {"tolerance", s.certify_tolerance},
                      {"converged", s.bound->converged}, {"boxes", s.bound->boxes}, {"sides_tried", s.bound->attempts},
                      {"seconds", s.bound->seconds}};
  return j;
}

std::string to_text(const CubeSummary& s) {
  const Geometry<double>& g = s.geometry;
  const Cube& cube = s.cube;
  std::string t = s.check ? format("The config's cube, centre (%g, %g, %g) mm, side %g mm, config %s\n", cube.center[0],
                                   cube.center[1], cube.center[2], cube.side, s.config_source.c_str())
                          : format("The largest axis-aligned cube found inside the %s workspace "
                                   "(stroke [%g, %g] mm), config %s\ncentre (%.6f, %.6f, %.6f) mm, side %.6f mm\n",
                                   s.limited ? "stroke- and joint-limited" : "stroke-limited", g.stroke_min, g.stroke_max,
                                   s.config_source.c_str(), cube.center[0], cube.center[1], cube.center[2], cube.side);
  t += "rod lengths over the cube:\n" + rods_table(g, s.rods);
  if (s.limited) t += "joint tilts over the cube (machine.joint_limits):\n" + joints_table(g, s.rods);
  if (s.margin < 0.0) t += format("OUTSIDE the workspace: a rod leaves its stroke by %.6f mm\n", -s.margin);
  else if (!s.within_joints)
    t += format("OUTSIDE the workspace: %s %.6f deg beyond its limit\n", joint_tilts_phrase(kJointKinds[s.joint_kind]),
                -s.joint_margin * kDegPerRad);
  else if (s.limited)
    t += format("inside the workspace: worst margin %.6f mm, joints %.6f deg\n", s.margin, s.joint_margin * kDegPerRad);
  else t += format("inside the workspace: worst margin %.6f mm\n", s.margin);
  if (s.bound)
    t += format("certified: no axis-aligned cube of a side above %.6f mm lies inside the workspace (side attained %.6f mm, "
                "gap %.6f mm; %ld centre boxes, %d sides tried, %.2f s)%s\n",
                s.bound->side_upper, s.bound->side_attained, s.bound->side_upper - s.bound->side_attained, s.bound->boxes,
                s.bound->attempts, s.bound->seconds, s.bound->converged ? "" : " NOT CONVERGED");
  if (s.bound && s.limited)
    t += "  (the proof bounds the stroke-limited workspace; the joint limits only shrink it, so the bound holds, "
         "but the gap is to the cube found within the joint limits)\n";
  return t;
}

CubeSummary compute(const Config& config, const CubeOptions& o) {
  if (o.check && o.certify) throw UsageError("--check excludes --certify");
  check_bounds("--certify-tol", o.certify_tolerance, bounds::cube_certify_tolerance);
  check_bounds("--threads", o.threads, bounds::threads);
  return compute_cube(config, o);
}

Result cube(const Config& config, const CubeOptions& o) {
  const CubeSummary s = compute(config, o);
  Result result = rendered(s, o.json);
  if (s.bound && !s.bound->converged) {
    result.warnings.push_back(format("cube --certify: the box limit was reached before the gap met --certify-tol"));
    return finish(result, kExitKinematics);
  }
  if (s.margin < 0.0) {
    result.warnings.push_back(format("cube --check: the cube leaves the workspace by %.6f mm", -s.margin));
    return finish(result, kExitKinematics);
  }
  if (!s.within_joints) {
    const std::size_t k = static_cast<std::size_t>(s.joint_kind);
    result.warnings.push_back(format("cube --check: the cube leaves the joint limits: %s up to %.6f deg, "
                                     "%.6f deg beyond machine.joint_limits.%s, at (%.3f, %.3f, %.3f) mm",
                                     joint_tilts_phrase(kJointKinds[s.joint_kind]), s.rods.max_tilt[k] * kDegPerRad,
                                     -s.joint_margin * kDegPerRad, to_string(kJointKinds[s.joint_kind]), s.rods.argmax_tilt[k][0],
                                     s.rods.argmax_tilt[k][1], s.rods.argmax_tilt[k][2]));
    return finish(result, kExitKinematics);
  }
  return finish(result, kExitOk);
}

}  // namespace tricept::app
