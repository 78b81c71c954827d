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
    if (bound->side_attained > cube.side) {
      cube = bound->attained;
      rods = rod_ranges_over_cube(g, cube);
      margin = stroke_margin(g, rods);
    }
  }
  const bool inside = margin >= 0.0;
  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "cube";
    j["config"] = config.source;
    j["status"] = inside ? "ok" : "out_of_stroke";
    j["mode"] = o.check ? "check" : "largest";
    j["cube"] = {{"center", to_json_vector(cube.center)}, {"side", cube.side}};
    j["inside_workspace"] = inside;
    j["margin"] = margin;
    j["stroke"] = {config.model.geometry.stroke_min, config.model.geometry.stroke_max};
    // A calibrated machine's controller commands other lengths than the joint-to-joint ones: its
    // joint limits are the commanded lengths at the stroke's ends, per rod.
    if (!g.rod_offset.isZero(0.0) || !g.rod_scale.isZero(0.0)) {
      const Eigen::Vector3d lo = commanded_of_joint_lengths(g, Eigen::Vector3d(Eigen::Vector3d::Constant(g.stroke_min)));
      const Eigen::Vector3d hi = commanded_of_joint_lengths(g, Eigen::Vector3d(Eigen::Vector3d::Constant(g.stroke_max)));
      j["commanded_stroke"] = {{lo[0], hi[0]}, {lo[1], hi[1]}, {lo[2], hi[2]}};
    }
    j["rods"] = rods_json(g, rods);
    if (bound)
      j["certified"] = {{"side_upper_bound", bound->side_upper}, {"side_attained", bound->side_attained},
                        {"gap", bound->side_upper - bound->side_attained}, {"tolerance", o.certify_tolerance},
                        {"converged", bound->converged}, {"boxes", bound->boxes}, {"sides_tried", bound->attempts},
                        {"seconds", bound->seconds}};
    result.document = j;
  } else {
    std::string s = o.check ? format("The config's cube, centre (%g, %g, %g) mm, side %g mm, config %s\n", cube.center[0],
                                     cube.center[1], cube.center[2], cube.side, config.source.c_str())
                            : format("The largest axis-aligned cube found inside the stroke-limited workspace "
                                     "(stroke [%g, %g] mm), config %s\ncentre (%.6f, %.6f, %.6f) mm, side %.6f mm\n",
                                     config.model.geometry.stroke_min, config.model.geometry.stroke_max, config.source.c_str(),
                                     cube.center[0], cube.center[1], cube.center[2], cube.side);
    s += "rod lengths over the cube:\n" + rods_table(g, rods);
    s += inside ? format("inside the workspace: worst margin %.6f mm\n", margin)
                : format("OUTSIDE the workspace: a rod leaves its stroke by %.6f mm\n", -margin);
    if (bound)
      s += format("certified: no axis-aligned cube of a side above %.6f mm lies inside the workspace (side attained %.6f mm, "
                  "gap %.6f mm; %ld centre boxes, %d sides tried, %.2f s)%s\n",
                  bound->side_upper, bound->side_attained, bound->side_upper - bound->side_attained, bound->boxes, bound->attempts,
                  bound->seconds, bound->converged ? "" : " NOT CONVERGED");
    result.text += (s);
  }
  if (bound && !bound->converged) {
    result.warnings.push_back(format("cube --certify: the box limit was reached before the gap met --certify-tol"));
    return finish(result, kExitKinematics);
  }
  if (!inside) {
    result.warnings.push_back(format("cube --check: the cube leaves the workspace by %.6f mm", -margin));
    return finish(result, kExitKinematics);
  }
  return finish(result, kExitOk);
}

}  // namespace tricept::app
