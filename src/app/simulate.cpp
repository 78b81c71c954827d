// tricept-unc simulate: synthetic tool-point measurements of a machine whose deviations are known.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>
#include <optional>

#include "app/simulate.hpp"
#include "app/measurement_input.hpp"
#include "app/iso230_2.hpp"
#include "app/iso230_4.hpp"
#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/model.hpp"
#include "io/measurements.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "io/staging.hpp"
#include "tricept/acceptance/iso9283.hpp"
#include "tricept/calibration/simulate.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/uncertainty/input_sampler.hpp"
#include "tricept/uncertainty/random.hpp"

namespace tricept::app {

namespace {

/// simulate --iso9283: the true machine, commanded by the nominal inverse kinematics of the test
/// poses, cycle by cycle (P1 to P5 in each), its per-move inputs (the truth's `repeatability`
/// section) drawn at every move, the instrument's noise added to each coordinate. One random
/// stream a move (seeded, in the test's order).
SimulateSummary iso9283_cycles(const Config& nominal, const Config& truth, const SimulateOptions& o) {
  const int cycles = o.iso_cycles == 0 ? 30 : o.iso_cycles;
  check_bounds("--cycles", cycles, bounds::iso_cycles);
  check_bounds("--plane", o.iso_plane, bounds::iso_plane);
  if (o.iso_cube != "largest" && o.iso_cube != "config")
    throw UsageError("simulate: --cube: expected largest or config, got '" + o.iso_cube + "'");
  if (o.poses > 0 || !o.plan.empty() || o.outliers > 0.0 || o.temperature_range || tracker_from_options(o.tracker, "simulate"))
    throw UsageError("simulate --iso9283: the test's poses only (no --poses, --plan, --outliers, --tracker, --temperature-range)");
  const bool instrument = o.frame == MeasurementFrame::instrument;
  if (o.registration && !instrument) throw UsageError("simulate: --registration needs --frame instrument");
  if (o.registration) check_finite_value(*o.registration, "simulate", "--registration");
  const Registration registration = o.registration.value_or(Registration::Zero());
  const Eigen::Matrix3d R = rotation_of_vector(registration.head<3>());
  const Cube cube = iso9283_test_cube(nominal, o.iso_cube, "simulate --iso9283");
  const std::array<Eigen::Vector3d, kIsoPoses> P = iso9283_poses(cube, o.iso_plane);
  const Geometry<double>& g_nominal = nominal.model.geometry;
  const Geometry<double>& g_true = truth.model.geometry;
  const ErrorModel& per_move = truth.repeatability;
  const detail::InputSampler sampler(per_move, truth.repeatability_distributions);
  const auto D_move = per_move.directions();
  std::array<Eigen::Vector3d, kIsoPoses> commanded;
  std::array<Pose<double>, kIsoPoses> start;
  for (int k = 0; k < kIsoPoses; ++k) {
    const InverseResult<double> ik = inverse_kinematics(g_nominal, P[static_cast<std::size_t>(k)]);
    require_status(ik.status, format("simulate --iso9283: pose P%d (%g, %g, %g) mm", k + 1, P[static_cast<std::size_t>(k)][0],
                                     P[static_cast<std::size_t>(k)][1], P[static_cast<std::size_t>(k)][2]));
    commanded[static_cast<std::size_t>(k)] = ik.commanded;
    start[static_cast<std::size_t>(k)] = ik.pose;
  }
  SimulateSummary out;
  out.iso9283 = true;
  out.comment = format("# tricept-unc simulate --iso9283: truth %s (%d per-move inputs), nominal %s, cube %s (centre %.6f, %.6f, "
                            "%.6f mm, side %.6f mm), plane %d, %d cycles, noise %g mm, seed %llu, %s frame%s\n",
                            o.truth.c_str(), per_move.size(), nominal.source.c_str(), o.iso_cube.c_str(), cube.center[0], cube.center[1],
                            cube.center[2], cube.side, o.iso_plane, cycles, o.noise, static_cast<unsigned long long>(o.seed),
                            name_of(o.frame), instrument ? (" (registration " + text_of(registration) + ")").c_str() : "");
  for (int j = 0; j < cycles; ++j)
    for (int k = 0; k < kIsoPoses; ++k) {
      TrialRng rng(o.seed, static_cast<std::uint64_t>(j) * kIsoPoses + static_cast<std::uint64_t>(k));
      ParameterVector<double> theta = ParameterVector<double>::Zero();
      if (per_move.size() > 0) theta = D_move * sampler.draw_inputs(rng);
      const Geometry<double> g = perturbed_geometry(g_true, theta);
      const ForwardResult<double> fk =
          forward_kinematics(g, joint_lengths_of_commanded(g, commanded[static_cast<std::size_t>(k)]), start[static_cast<std::size_t>(k)]);
      if (!has_pose(fk.status))
        throw KinematicsError(format("simulate --iso9283: the true machine has no pose at P%d, cycle %d (%s)", k + 1, j + 1,
                                     std::string(to_string(fk.status)).c_str()));
      Eigen::Vector3d x = fk.point + o.noise * rng.normal3();
      if (instrument) x = R * x + registration.tail<3>();
      out.cycles.push_back({k + 1, j + 1, x});
    }
  return out;
}

/// simulate --iso230-2: the true machine, commanded by the nominal inverse kinematics of the
/// line's targets in ISO 230-2's standard test cycle (targets 1 to m up, m to 1 down, n times),
/// its per-move inputs drawn at every approach, the interferometer's noise added to each
/// deviation e . (x - P_i). One random stream an approach (seed, then its index in the test).
SimulateSummary line_test(const Config& nominal, const Config& truth, const SimulateOptions& o) {
  if (o.poses > 0 || !o.plan.empty() || o.outliers > 0.0 || o.temperature_range || tracker_from_options(o.tracker, "simulate") ||
      o.frame != MeasurementFrame::machine || o.registration || o.iso9283 || o.iso230_4)
    throw UsageError("simulate --iso230-2: the line only (no --poses, --plan, --outliers, --tracker, --temperature-range, --frame, --iso9283, --iso230-4)");
  const int n = o.iso_cycles == 0 ? 5 : o.iso_cycles;
  check_bounds("--cycles", n, bounds::iso_cycles);
  const Iso230Line line = iso230_line(nominal, o.axis, o.through, o.length, o.targets, o.iso_cube, "simulate --iso230-2");
  const int m = static_cast<int>(line.targets.size());
  std::vector<Eigen::Vector3d> commanded;
  std::vector<Pose<double>> start;
  for (int i = 0; i < m; ++i) {
    const InverseResult<double> ik = inverse_kinematics(nominal.model.geometry, line.targets[static_cast<std::size_t>(i)]);
    if (ik.status != Status::ok)
      throw UsageError(format("simulate --iso230-2: target %d (%.3f, %.3f, %.3f) mm: %s (a shorter --length or another --through)", i + 1,
                              line.targets[static_cast<std::size_t>(i)][0], line.targets[static_cast<std::size_t>(i)][1],
                              line.targets[static_cast<std::size_t>(i)][2], std::string(to_string(ik.status)).c_str()));
    commanded.push_back(ik.commanded);
    start.push_back(ik.pose);
  }
  const ErrorModel& per_move = truth.repeatability;
  const detail::InputSampler sampler(per_move, truth.repeatability_distributions);
  const auto D_move = per_move.directions();
  SimulateSummary out;
  out.line = true;
  long index = 0;
  const auto approach = [&](int i, int j, bool up) {
    TrialRng rng(o.seed, static_cast<std::uint64_t>(index++));
    ParameterVector<double> theta = ParameterVector<double>::Zero();
    if (per_move.size() > 0) theta = D_move * sampler.draw_inputs(rng);
    const Geometry<double> g = perturbed_geometry(truth.model.geometry, theta);
    const ForwardResult<double> fk =
        forward_kinematics(g, joint_lengths_of_commanded(g, commanded[static_cast<std::size_t>(i)]), start[static_cast<std::size_t>(i)]);
    if (!has_pose(fk.status))
      throw KinematicsError(format("simulate --iso230-2: the true machine has no pose at target %d, cycle %d (%s)", i + 1, j + 1,
                                   std::string(to_string(fk.status)).c_str()));
    out.approaches.push_back({i + 1, j + 1, up, line.direction.dot(fk.point - line.targets[static_cast<std::size_t>(i)]) + o.noise * rng.normal()});
  };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) approach(i, j, true);
    for (int i = m - 1; i >= 0; --i) approach(i, j, false);
  }
  out.comment = format("# tricept-unc simulate --iso230-2: truth %s (%d per-move inputs), nominal %s, along %s through (%.6f, %.6f, %.6f) mm, "
                       "%d targets over %.6f mm, %d cycles, noise %g mm, seed %llu\n",
                       o.truth.c_str(), per_move.size(), nominal.source.c_str(), o.axis.c_str(), line.through[0], line.through[1], line.through[2],
                       m, line.length, n, o.noise, static_cast<unsigned long long>(o.seed));
  return out;
}

/// simulate --iso230-4: the true machine driven around the circle by the nominal command (through
/// the rods' loops at the feed when given), ccw then cw, its per-move inputs drawn at every
/// point, the ballbar's noise added to each reading. One random stream a point.
SimulateSummary ballbar_test(const Config& nominal, const Config& truth, const SimulateOptions& o) {
  if (o.poses > 0 || !o.plan.empty() || o.outliers > 0.0 || o.temperature_range || tracker_from_options(o.tracker, "simulate") ||
      o.frame != MeasurementFrame::machine || o.registration || o.iso9283 || o.iso230_2)
    throw UsageError("simulate --iso230-4: the circle only (no --poses, --plan, --outliers, --tracker, --temperature-range, --frame, --iso9283, --iso230-2)");
  check_bounds("--points", o.ballbar_points, bounds::iso230_4_points);
  const ResolvedCircle c = resolve_circle(nominal, o.ballbar_centre, o.ballbar_radius, o.circle_plane, o.iso_cube, "simulate --iso230-4");
  const std::optional<ServoLag> servo = servo_of(o.feed, o.servo_gain, "simulate --iso230-4");
  Iso230_4Command command[2];
  circle_command(nominal, c.circle, o.ballbar_points, servo ? &*servo : nullptr, "simulate --iso230-4", command);
  SimulateSummary out;
  out.ballbar = true;
  const Status st = iso230_4_simulate(truth.model.geometry, truth.repeatability, truth.repeatability_distributions, c.circle, command, o.noise,
                                      o.seed, out.ccw, out.cw);
  if (st != Status::ok)
    throw KinematicsError("simulate --iso230-4: the true machine has no pose at a point of the circle (" + std::string(to_string(st)) + ")");
  out.comment = format("# tricept-unc simulate --iso230-4: truth %s (%d per-move inputs), nominal %s, centre (%.6f, %.6f, %.6f) mm, R %.6f mm, "
                       "plane %s, %d points each way, %s, noise %g mm, seed %llu\n",
                       o.truth.c_str(), truth.repeatability.size(), nominal.source.c_str(), c.circle.centre[0], c.circle.centre[1],
                       c.circle.centre[2], c.circle.radius, o.circle_plane.c_str(), o.ballbar_points,
                       servo ? format("feed %g mm/min, gains %g, %g, %g 1/s", o.feed, servo->gain[0], servo->gain[1], servo->gain[2]).c_str()
                             : "quasi-static",
                       o.noise, static_cast<unsigned long long>(o.seed));
  return out;
}

}  // namespace

SimulateSummary compute(const Config& nominal, const SimulateOptions& o) {
  if (o.truth.empty()) throw UsageError("simulate: --truth CONFIG is required");
  if (o.iso9283 || o.iso230_4 || o.iso230_2) {
    check_bounds("--noise", o.noise, bounds::noise);
    const Config truth = load_config_file(o.truth);
    return o.iso230_4 ? ballbar_test(nominal, truth, o) : o.iso230_2 ? line_test(nominal, truth, o) : iso9283_cycles(nominal, truth, o);
  }
  if (o.poses != 0) check_bounds("--poses", o.poses, bounds::simulate_poses);
  check_bounds("--noise", o.noise, bounds::noise);
  check_bounds("--outliers", o.outliers, bounds::outliers);
  check_bounds("--tracker-k", o.tracker.k, bounds::tracker_k);
  check_bounds("--reference-temperature", o.reference_temperature, bounds::temperature);
  const Config truth = load_config_file(o.truth);
  if ((o.poses > 0) == !o.plan.empty()) throw UsageError("simulate: give exactly one of --poses N and --plan FILE");
  SimulationOptions so;
  so.noise_mm = o.noise;
  so.outlier_fraction = o.outliers;
  so.seed = o.seed;
  so.frame = o.frame;
  if (o.registration) {
    if (so.frame != MeasurementFrame::instrument) throw UsageError("simulate: --registration needs --frame instrument");
    check_finite_value(*o.registration, "simulate", "--registration");
    so.registration = *o.registration;
  }
  if (const std::optional<TrackerModel> tracker = tracker_from_options(o.tracker, "simulate")) {
    so.use_tracker = true;
    so.tracker = *tracker;
  }
  const std::vector<Eigen::Vector3d> commanded =
      o.plan.empty() ? commanded_in_cube(nominal, o.poses, o.seed, "simulate") : commanded_from_csv(read_csv_file(o.plan));
  // Temperatures: each pose's uniform in the range (its own stream), the truth's thermal input
  // (its direction per K on the truth's geometry) moving the true machine; with several thermal
  // inputs (one an element), each element's drawn on a stream of its own, a column T_NAME each.
  std::vector<std::array<double, kMaxThermalTerms>> temperature;
  std::vector<std::string> columns;
  if (o.temperature_range) {
    const Eigen::Vector2d t = *o.temperature_range;
    if (!(t[0] <= t[1]) || !(t[0] >= -273.15) || !(t[1] <= 1000.0))
      throw UsageError("simulate: --temperature-range: expected T1 <= T2 within [-273.15, 1000] degC, got '" + text_of(t) + "'");
    const std::vector<const Input*> inputs = thermal_inputs_of(truth);
    if (inputs.empty() || inputs.size() > static_cast<std::size_t>(kMaxThermalTerms))
      throw UsageError(format("simulate: --temperature-range: the truth's config needs one thermal input (thermal.NAME with its expansion), or "
                              "one an element (at most %d), it has %zu", kMaxThermalTerms, inputs.size()));
    for (std::size_t j = 0; j < inputs.size(); ++j) {
      so.thermal_direction[j] = inputs[j]->direction;
      columns.push_back(inputs.size() == 1 ? std::string("T") : "T_" + inputs[j]->name.substr(8));
    }
    for (std::size_t k = 0; k < commanded.size(); ++k) {
      std::array<double, kMaxThermalTerms> T{}, dT{};
      for (std::size_t j = 0; j < inputs.size(); ++j) {
        TrialRng rng(o.seed ^ (0x7E3BULL + 0x10000ULL * j), static_cast<std::uint64_t>(k));
        T[j] = t[0] + (t[1] - t[0]) * rng.uniform();
        dT[j] = T[j] - o.reference_temperature;
      }
      temperature.push_back(T);
      so.temperature_deviation_K.push_back(dT);
    }
  }
  const SimulationResult sim = simulate_measurements(nominal.model.geometry, truth.model.geometry, commanded, so);
  if (sim.status == Status::invalid_input) throw UsageError("simulate: " + sim.message);
  if (sim.status != Status::ok) throw KinematicsError("simulate: " + sim.message);
  std::string noise = format("noise %g mm", o.noise);
  if (so.use_tracker)
    noise = format("tracker at (%g, %g, %g) mm, MPE range %g um + %g um/m, transverse %g um + %g um/m, k = %g", so.tracker.station[0],
                   so.tracker.station[1], so.tracker.station[2], so.tracker.range_um, so.tracker.range_um_per_m,
                   so.tracker.transverse_um, so.tracker.transverse_um_per_m, so.tracker.coverage_factor);
  if (!temperature.empty())
    noise += format(", temperatures %s degC (reference %g degC)", text_of(*o.temperature_range).c_str(), o.reference_temperature);
  SimulateSummary s;
  s.comment = format("# tricept-unc simulate: truth %s, nominal %s, %zu poses, %s, outliers %g, seed %llu, %s frame\n",
                            o.truth.c_str(), nominal.source.c_str(), commanded.size(), noise.c_str(), o.outliers,
                            static_cast<unsigned long long>(o.seed), name_of(o.frame));
  s.tracker = so.use_tracker;
  s.measurements = sim.measurements;
  s.temperature = std::move(temperature);
  s.temperature_columns = std::move(columns);
  return s;
}

std::string to_text(const SimulateSummary& s) {
  std::string text = s.comment;
  if (s.line) {
    text += "target,cycle,direction,deviation\n";
    for (const SimulatedApproach& a : s.approaches) text += format("%d,%d,%c,%.9f\n", a.target, a.cycle, a.up ? '+' : '-', a.deviation);
    return text;
  }
  if (s.ballbar) {
    text += "direction,angle,deviation\n";
    for (const auto& [name, p] : {std::pair{"ccw", &s.ccw}, std::pair{"cw", &s.cw}})
      for (std::size_t k = 0; k < p->angle.size(); ++k) {
        double a = p->angle[k] * 180.0 / std::numbers::pi;
        a -= 360.0 * std::floor(a / 360.0);
        text += format("%s,%.9f,%.6f\n", name, a >= 360.0 ? 0.0 : a, 1e3 * p->deviation[k]);
      }
    return text;
  }
  if (s.iso9283) {
    text += "pose,cycle,x,y,z\n";
    for (const SimulatedCycle& c : s.cycles) text += format("P%d,%d,%.9f,%.9f,%.9f\n", c.pose, c.cycle, c.point[0], c.point[1], c.point[2]);
    return text;
  }
  text += s.tracker ? "id,A0,A1,A-1,x,y,z,sxx,sxy,sxz,syy,syz,szz" : "id,A0,A1,A-1,x,y,z,sigma";
  for (const std::string& c : s.temperature_columns) text += "," + c;
  text += "\n";
  for (std::size_t k = 0; k < s.measurements.size(); ++k) {
    const ToolPointMeasurement& m = s.measurements[k];
    text += format("%s,%.12f,%.12f,%.12f,%.9f,%.9f,%.9f", m.id.c_str(), m.commanded[0], m.commanded[1], m.commanded[2], m.point[0],
                   m.point[1], m.point[2]);
    if (s.tracker) {
      const Eigen::Matrix3d& C = m.covariance;
      text += format(",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", C(0, 0), C(0, 1), C(0, 2), C(1, 1), C(1, 2), C(2, 2));
    } else {
      text += format(",%.9g", m.sigma[0]);
    }
    for (std::size_t j = 0; j < s.temperature_columns.size(); ++j) text += format(",%.6f", s.temperature[k][j]);
    text += "\n";
  }
  return text;
}

Result simulate(const Config& nominal, const SimulateOptions& o) {
  const std::string text = to_text(compute(nominal, o));
  Result result;
  if (o.out.empty() || o.out == "-")
    result.text = text;
  else
    write_file_atomic(o.out, text);
  return result;
}

}  // namespace tricept::app
