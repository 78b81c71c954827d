// tricept-unc simulate: synthetic tool-point measurements of a machine whose deviations are known.
#include <cstdio>
#include <optional>

#include "commands.hpp"
#include "errors.hpp"
#include "model_glue.hpp"
#include "measurements.hpp"
#include "options.hpp"
#include "output.hpp"
#include "staging.hpp"
#include "tricept/calibration/simulate.hpp"
#include "tricept/kinematics/inverse.hpp"

namespace tricept::cli {

int run_simulate(const SimulateOptions& o) {
  const Config nominal = load_config(o.common);
  const Config truth = load_config_file(o.truth);
  if ((o.poses > 0) == !o.plan.empty()) throw UsageError("simulate: give exactly one of --poses N and --plan FILE");
  if (o.frame != "machine" && o.frame != "instrument")
    throw UsageError("simulate: --frame: expected machine or instrument, got '" + o.frame + "'");
  SimulationOptions so;
  so.noise_mm = o.noise;
  so.outlier_fraction = o.outliers;
  so.seed = o.seed;
  so.frame = o.frame == "instrument" ? MeasurementFrame::instrument : MeasurementFrame::machine;
  if (!o.registration.empty()) {
    if (so.frame != MeasurementFrame::instrument) throw UsageError("simulate: --registration needs --frame instrument");
    const std::vector<std::string> parts = split_list(o.registration);
    if (parts.size() != 6)
      throw UsageError("simulate: --registration: expected wx,wy,wz,tx,ty,tz (6 numbers), got '" + o.registration + "'");
    const auto v = parse_numbers<6>(parts, {"wx", "wy", "wz", "tx", "ty", "tz"}, "simulate --registration");
    for (int k = 0; k < 6; ++k) so.registration[k] = v[static_cast<std::size_t>(k)];
  }
  if (const std::optional<TrackerModel> tracker = tracker_from_options(o.tracker, "simulate")) {
    so.use_tracker = true;
    so.tracker = *tracker;
  }
  const std::vector<Eigen::Vector3d> commanded =
      o.plan.empty() ? commanded_in_cube(nominal, o.poses, o.seed, "simulate") : commanded_from_csv(read_csv_file(o.plan));
  const SimulationResult sim = simulate_measurements(nominal.model.geometry, truth.model.geometry, commanded, so);
  if (sim.status == Status::invalid_input) throw UsageError("simulate: " + sim.message);
  if (sim.status != Status::ok) throw KinematicsError("simulate: " + sim.message);
  std::string noise = format("noise %g mm", o.noise);
  if (so.use_tracker)
    noise = format("tracker at (%g, %g, %g) mm, MPE range %g um + %g um/m, transverse %g um + %g um/m, k = %g", so.tracker.station[0],
                   so.tracker.station[1], so.tracker.station[2], so.tracker.range_um, so.tracker.range_um_per_m,
                   so.tracker.transverse_um, so.tracker.transverse_um_per_m, so.tracker.coverage_factor);
  std::string text = format("# tricept-unc simulate: truth %s, nominal %s, %zu poses, %s, outliers %g, seed %llu, %s frame\n",
                            o.truth.c_str(), nominal.source.c_str(), commanded.size(), noise.c_str(), o.outliers,
                            static_cast<unsigned long long>(o.seed), o.frame.c_str());
  text += so.use_tracker ? "id,A0,A1,A-1,x,y,z,sxx,sxy,sxz,syy,syz,szz\n" : "id,A0,A1,A-1,x,y,z,sigma\n";
  for (const ToolPointMeasurement& m : sim.measurements) {
    text += format("%s,%.12f,%.12f,%.12f,%.9f,%.9f,%.9f", m.id.c_str(), m.commanded[0], m.commanded[1], m.commanded[2], m.point[0],
                   m.point[1], m.point[2]);
    if (so.use_tracker) {
      const Eigen::Matrix3d& C = m.covariance;
      text += format(",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", C(0, 0), C(0, 1), C(0, 2), C(1, 1), C(1, 2), C(2, 2));
    } else {
      text += format(",%.9g\n", m.sigma[0]);
    }
  }
  if (o.out.empty() || o.out == "-")
    write_stdout(text);
  else
    write_file_atomic(o.out, text);
  return kExitOk;
}

}  // namespace tricept::cli
