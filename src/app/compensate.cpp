// tricept-unc compensate: a program (G-code or a CSV of points) corrected for a calibrated machine
// whose controller keeps its nominal kinematics: every point Q becomes the commanded point Q_c
// with FK_calibrated(IK_controller(Q_c)) = Q (compensate_point), written as the same program.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/compensate.hpp"
#include "app/temperature.hpp"
#include "app/tool_length.hpp"
#include "app/stiffness.hpp"
#include "tricept/stiffness/loads.hpp"
#include "app/analyses.hpp"
#include "app/model.hpp"
#include "app/options.hpp"
#include "io/config.hpp"
#include "io/csv.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "io/path_input.hpp"
#include "io/program_rewrite.hpp"
#include "io/sha256.hpp"
#include "io/staging.hpp"
#include "io/text.hpp"
#include "tricept/compensation.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/support/parallel.hpp"
#include "tricept/support/symmetric3.hpp"

namespace tricept::app {
namespace {

std::string whole_file(const std::string& path, const char* what) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw UsageError(format("compensate: cannot read %s '%s': %s", what, path.c_str(), std::strerror(errno)));
  std::string text;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) text.append(buffer, n);
  std::fclose(f);
  return text;
}

/// The controller's config: --controller, else the nominal the calibration records (unchanged
/// since: its SHA-256 is checked).
Config controller_config(const CompensateOptions& o, const Config& cal) {
  if (!o.controller.empty()) return load_config_file(o.controller);
  if (cal.calibration_nominal.empty())
    throw UsageError("compensate: " + o.calibration + " records no nominal config (not written by tricept-unc calibrate?): "
                     "give the controller's with --controller NOMINAL.yaml");
  if (cal.calibration_nominal == "paper") return parse_config(paper_config_text(), "<built-in: data/tricept-paper.yaml>");
  const std::string text = whole_file(cal.calibration_nominal, "the calibration's nominal config");
  if (sha256_hex(text) != cal.calibration_nominal_sha256)
    throw UsageError("compensate: " + cal.calibration_nominal + " has changed since the calibration (its SHA-256 differs from the one "
                     + o.calibration + " records): give the controller's config with --controller");
  return parse_config(text, cal.calibration_nominal);
}

/// Refuses a calibration of another machine than the controller's: a joint, the tool or the
/// central joint more than 1 mm apart, a rod scale beyond 1e-3, or other strokes.
void require_same_machine(const Geometry<double>& controller, const Geometry<double>& machine, const std::string& cal,
                          const std::string& ctl) {
  double worst = 0.0;
  std::string what;
  const auto check = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const std::string& name) {
    const double d = (a - b).norm();
    if (d > worst) worst = d, what = name;
  };
  const char* rods = "ABC";
  for (int i = 0; i < kRodCount; ++i) {
    check(controller.base_joints[i], machine.base_joints[i], std::string("base joint ") + rods[i]);
    check(controller.platform_joints[i], machine.platform_joints[i], std::string("platform joint ") + rods[i]);
  }
  check(controller.tool, machine.tool, "the tool");
  check(controller.central_joint, machine.central_joint, "the central joint");
  check(controller.rod_offset, machine.rod_offset, "a rod offset");
  if (worst > 1.0)
    throw UsageError(format("compensate: %s is a calibration of another machine than the controller's %s (%s differs by %.3f mm; a "
                            "calibration moves parts by micrometres)", cal.c_str(), ctl.c_str(), what.c_str(), worst));
  if ((machine.rod_scale - controller.rod_scale).cwiseAbs().maxCoeff() > 1e-3 || machine.stroke_min != controller.stroke_min ||
      machine.stroke_max != controller.stroke_max)
    throw UsageError(format("compensate: %s is a calibration of another machine than the controller's %s (its rod scales or stroke differ)",
                            cal.c_str(), ctl.c_str()));
}


/// A volumetric compensation table: the corrections Q_c - Q at the nodes of an n^3 grid over
/// the cube, x fastest, then y, then z.
struct Table {
  int n = 0;
  Cube cube;
  std::vector<Eigen::Vector3d> d;  ///< [mm]
  const Eigen::Vector3d& at(int i, int j, int k) const { return d[static_cast<std::size_t>((k * n + j) * n + i)]; }
  double spacing() const { return cube.side / (n - 1); }
  /// Trilinear interpolation of the corrections at Q (inside the cube).
  Eigen::Vector3d interpolate(const Eigen::Vector3d& Q) const {
    const Eigen::Vector3d u = (Q - cube.lower()) / spacing();
    int c[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = std::clamp(static_cast<int>(std::floor(u[a])), 0, n - 2);
      f[a] = u[a] - c[a];
    }
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (int corner = 0; corner < 8; ++corner) {
      const int di = corner & 1, dj = (corner >> 1) & 1, dk = (corner >> 2) & 1;
      const double w = (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]);
      r += w * at(c[0] + di, c[1] + dj, c[2] + dk);
    }
    return r;
  }
};

/// The springs and loads of --deflection (the controller config's), or none.
using Sag = const StiffnessSection*;

/// The point the geometric compensation aims at for target Q: Q itself, or with --deflection the
/// point whose deflected landing is Q (sag_compensated_target), its |d| in `sag_mm`.
Status aim_of(const Geometry<double>& machine, Sag sag, const Eigen::Vector3d& Q, Eigen::Vector3d& aim, double& sag_mm) {
  aim = Q;
  sag_mm = 0.0;
  if (sag == nullptr) return Status::ok;
  const SagAim a = sag_compensated_target(machine, sag->springs, *sag->loads, Q);
  aim = a.aim;
  sag_mm = a.deflection.norm();
  return a.status;
}

/// The corrections at the points of an m^3 grid over the cube (x fastest), on threads; throws
/// KinematicsError at a point the calibrated machine cannot reach within its stroke; `cancel`
/// stops it (the analysis' token).
std::vector<Eigen::Vector3d> corrections_on_grid(const Geometry<double>& controller, const Geometry<double>& machine, const Cube& cube,
                                                 int m, int threads, const std::atomic<bool>* cancel, Sag sag, double* largest_sag) {
  std::vector<Eigen::Vector3d> d(static_cast<std::size_t>(m) * m * m);
  std::vector<Status> status(d.size(), Status::ok);
  std::vector<double> sags(d.size(), 0.0);
  const double h = cube.side / (m - 1);
  parallel_for(m * m, threads, [&](int jk) {
    const int j = jk % m, k = jk / m;
    for (int i = 0; i < m; ++i) {
      const std::size_t at = static_cast<std::size_t>((k * m + j) * m + i);
      const Eigen::Vector3d Q = cube.lower() + h * Eigen::Vector3d(i, j, k);
      Eigen::Vector3d aim;
      status[at] = aim_of(machine, sag, Q, aim, sags[at]);
      if (status[at] != Status::ok) continue;
      const CompensationResult c = compensate_point(controller, machine, aim);
      status[at] = c.status;
      d[at] = c.commanded_point - Q;
    }
  }, cancel_flag(cancel));
  throw_if_cancelled(cancel);
  if (largest_sag) *largest_sag = std::max(*largest_sag, *std::max_element(sags.begin(), sags.end()));
  for (std::size_t at = 0; at < d.size(); ++at)
    if (status[at] != Status::ok) {
      const int i = static_cast<int>(at % m), j = static_cast<int>(at / m % m), k = static_cast<int>(at / m / m);
      const Eigen::Vector3d Q = cube.lower() + h * Eigen::Vector3d(i, j, k);
      throw KinematicsError(format("compensate: --table: the grid point (%.4f, %.4f, %.4f) mm of the cube cannot be compensated (%s): "
                                   "give a calibration whose workspace.cube the machine reaches", Q[0], Q[1], Q[2],
                                   std::string(to_string(status[at])).c_str()));
    }
  return d;
}

/// The table of n^3 nodes and its interpolation error: the largest |interpolated - exact| over
/// the points of the grid twice as fine that are not nodes (cell, face and edge centres) [mm].
std::pair<Table, double> table_with_error(const Geometry<double>& controller, const Geometry<double>& machine, const Cube& cube, int n,
                                          int threads, const std::atomic<bool>* cancel, Sag sag, double* largest_sag) {
  const int m = 2 * n - 1;
  const std::vector<Eigen::Vector3d> fine = corrections_on_grid(controller, machine, cube, m, threads, cancel, sag, largest_sag);
  Table t;
  t.n = n;
  t.cube = cube;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) t.d.push_back(fine[static_cast<std::size_t>((2 * k * m + 2 * j) * m + 2 * i)]);
  double worst = 0.0;
  const double h = cube.side / (m - 1);
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        if (i % 2 == 0 && j % 2 == 0 && k % 2 == 0) continue;
        const Eigen::Vector3d Q = cube.lower() + h * Eigen::Vector3d(i, j, k);
        worst = std::max(worst, (t.interpolate(Q) - fine[static_cast<std::size_t>((k * m + j) * m + i)]).norm());
      }
  return {std::move(t), worst};
}

/// The table's rows `x,y,z,dx,dy,dz` (each after `lead`, e.g. "T,"), x fastest.
void append_rows(std::string& csv, const Table& t, const std::string& lead) {
  for (int k = 0; k < t.n; ++k)
    for (int j = 0; j < t.n; ++j)
      for (int i = 0; i < t.n; ++i) {
        const Eigen::Vector3d Q = t.cube.lower() + t.spacing() * Eigen::Vector3d(i, j, k);
        const Eigen::Vector3d& d = t.at(i, j, k);
        csv += lead + program_coordinate(Q[0]) + "," + program_coordinate(Q[1]) + "," + program_coordinate(Q[2]) + "," +
               format("%.9f,%.9f,%.9f\n", d[0], d[1], d[2]);
      }
}

/// --temperatures: at least two, increasing.
const std::vector<double>& table_temperatures_of(const std::vector<double>& T) {
  for (std::size_t i = 1; i < T.size(); ++i)
    if (!(T[i] > T[i - 1])) throw UsageError(format("compensate: --temperatures: %g after %g: the temperatures must increase", T[i], T[i - 1]));
  if (T.size() < 2) throw UsageError("compensate: --temperatures: give two temperatures or more (T1,T2,... degC): one is --temperature");
  return T;
}

/// --table's request checked against the calibration `cal`: its cube, --step or --max-error.
const Cube& table_cube(const CompensateOptions& o, const Config& cal) {
  if (!cal.cube) throw UsageError("compensate: --table: " + o.calibration + " has no workspace.cube (the table's extent)");
  if (!(o.step > 0.0) && !(o.max_error_um > 0.0)) throw UsageError("compensate: --table needs --step MM or --max-error UM");
  if (o.step > 0.0 && o.max_error_um > 0.0) throw UsageError("compensate: give --step or --max-error, not both");
  return *cal.cube;
}

/// The tables' nodes a side: --step's, or --max-error's (the spacing halved from half the side
/// until `make(n)`, which builds the tables of n nodes a side and returns their largest
/// interpolation error [mm], is within it); `make` was last called with the returned n.
template <class Make>
int table_nodes(const CompensateOptions& o, const Cube& cube, Make make) {
  if (o.step > 0.0) {
    const double cells = std::ceil(cube.side / o.step - 1e-9);
    if (cells > 256) throw UsageError(format("compensate: --step %g mm: more than 256 cells along the cube's side %g mm", o.step, cube.side));
    const int n = static_cast<int>(std::max(1.0, cells)) + 1;
    (void)make(n);
    return n;
  }
  for (int n = 3;; n = 2 * n - 1) {
    const double error = make(n);
    if (1e3 * error <= o.max_error_um) return n;
    if (n > 129)
      throw UsageError(format("compensate: --max-error %g um: not reached with 256 cells a side (%.4g um at a spacing of %g mm)",
                              o.max_error_um, 1e3 * error, cube.side / (n - 1)));
  }
}

/// A table's summary: what every --table run reports (the caller adds its errors and temperatures).
CompensateSummary table_summary(const CompensateOptions& o, const Config& ctl, const Table& t, double largest, Sag sag, double largest_sag) {
  CompensateSummary out;
  out.calibration = o.calibration;
  out.controller = ctl.source;
  out.coverage_factor = o.coverage_factor;
  out.table = true;
  out.table_file = o.table;
  out.nodes_per_side = t.n;
  out.spacing_mm = t.spacing();
  out.largest_correction_mm = largest;
  out.deflection = sag != nullptr;
  out.counts.largest_sag = largest_sag;  // on the table's grid
  return out;
}

/// --table with --temperatures: one table a temperature on one grid (the finest any of them
/// needs), and the error of linear interpolation in T, checked at each interval's middle on the
/// grid twice as fine (the exact corrections of the machine at the middle temperature against
/// the two tables interpolated).
CompensateSummary compensation_tables_over_temperature(const CompensateOptions& o, const Config& reference, const Config& ctl, Sag sag) {
  const Cube& cube = table_cube(o, reference);
  const std::vector<double>& T = table_temperatures_of(o.temperatures);
  const auto machine_at = [&](double t) { return at_temperature(reference, format("%.17g", t), "compensate").config.model.geometry; };
  std::vector<Geometry<double>> machines;
  for (double t : T) machines.push_back(machine_at(t));
  const int threads = resolve_threads(o.threads);
  double largest_sag = 0.0, spatial = 0.0;
  std::vector<Table> tables;
  const int n = table_nodes(o, cube, [&](int nodes) {
    tables.clear();
    spatial = largest_sag = 0.0;
    for (const Geometry<double>& g : machines) {
      std::pair<Table, double> t = table_with_error(ctl.model.geometry, g, cube, nodes, threads, o.cancel, sag, &largest_sag);
      spatial = std::max(spatial, t.second);
      tables.push_back(std::move(t.first));
    }
    return spatial;
  });
  const int m = 2 * n - 1;
  double in_T = 0.0;
  for (std::size_t i = 0; i + 1 < T.size(); ++i) {
    const std::vector<Eigen::Vector3d> exact =
        corrections_on_grid(ctl.model.geometry, machine_at(0.5 * (T[i] + T[i + 1])), cube, m, threads, o.cancel, sag, nullptr);
    const double h = cube.side / (m - 1);
    for (int k = 0; k < m; ++k)
      for (int j = 0; j < m; ++j)
        for (int a = 0; a < m; ++a) {
          const Eigen::Vector3d Q = cube.lower() + h * Eigen::Vector3d(a, j, k);
          const Eigen::Vector3d d = 0.5 * (tables[i].interpolate(Q) + tables[i + 1].interpolate(Q));
          in_T = std::max(in_T, (d - exact[static_cast<std::size_t>((k * m + j) * m + a)]).norm());
        }
  }
  double largest = 0.0;
  for (const Table& t : tables)
    for (const Eigen::Vector3d& d : t.d) largest = std::max(largest, d.norm());
  std::string csv = format("# tricept-unc compensate --table --temperatures: corrections for the calibrated machine %s (sha256 %s), controller %s\n",
                           o.calibration.c_str(), sha256_hex(whole_file(o.calibration, "the calibration")).c_str(), ctl.source.c_str());
  csv += format("# one %dx%dx%d grid a temperature over the cube centre (%.6f, %.6f, %.6f) mm, side %.6f mm: spacing %.6f mm, x fastest, "
                "then y, then z, then T [degC]\n", n, n, n, cube.center[0], cube.center[1], cube.center[2], cube.side, tables.front().spacing());
  csv += format("# command the point Q + (dx, dy, dz) for the target Q at temperature T: trilinear in x, y, z and linear in T between the "
                "tables; errs at most %.6f um at the tables' temperatures and %.6f um between them (checked at each interval's middle on "
                "the grid twice as fine)\nT,x,y,z,dx,dy,dz\n", 1e3 * spatial, 1e3 * in_T);
  for (std::size_t i = 0; i < T.size(); ++i) append_rows(csv, tables[i], format("%.6g,", T[i]));
  AtomicFile file(o.table);
  file.write(csv);
  file.commit();
  CompensateSummary out = table_summary(o, ctl, tables.front(), largest, sag, largest_sag);
  out.table_temperatures = T;
  out.spatial_error_mm = spatial;
  out.temperature_error_mm = in_T;
  out.interpolation_error_mm = std::max(spatial, in_T);
  return out;
}

CompensateSummary compensation_table(const CompensateOptions& o, const Config& cal, const Config& ctl, Sag sag,
                                     const std::vector<TemperatureReading>& temperatures) {
  const Cube& cube = table_cube(o, cal);
  const int threads = resolve_threads(o.threads);
  std::pair<Table, double> best;
  double largest_sag = 0.0;
  (void)table_nodes(o, cube, [&](int n) {
    largest_sag = 0.0;
    best = table_with_error(ctl.model.geometry, cal.model.geometry, cube, n, threads, o.cancel, sag, &largest_sag);
    return best.second;
  });
  const Table& t = best.first;
  double largest = 0.0;
  for (const Eigen::Vector3d& d : t.d) largest = std::max(largest, d.norm());
  std::string csv = format("# tricept-unc compensate --table: corrections for the calibrated machine %s (sha256 %s), controller %s%s\n",
                           o.calibration.c_str(), sha256_hex(whole_file(o.calibration, "the calibration")).c_str(), ctl.source.c_str(),
                           temperature_note(temperatures).c_str());
  csv += format("# a %dx%dx%d grid over the cube centre (%.6f, %.6f, %.6f) mm, side %.6f mm: spacing %.6f mm, x fastest, then y, then z\n",
                t.n, t.n, t.n, cube.center[0], cube.center[1], cube.center[2], cube.side, t.spacing());
  csv += format("# command the point Q + (dx, dy, dz) for the target Q; trilinear interpolation errs at most %.6f um (checked on the grid "
                "twice as fine)\nx,y,z,dx,dy,dz\n", 1e3 * best.second);
  append_rows(csv, t, "");
  AtomicFile file(o.table);
  file.write(csv);
  file.commit();
  CompensateSummary out = table_summary(o, ctl, t, largest, sag, largest_sag);
  out.interpolation_error_mm = best.second;
  out.temperatures = temperatures;
  return out;
}

/// The commanded point Q_c that takes the calibrated machine to `Q` [mm, machine frame] under
/// the controller's nominal kinematics, counted into `sum` with what the compensated machine
/// still misses there; a target it cannot reach is a KinematicsError naming line `ln` and the
/// point in the line's frame (`frame`: the origin of the line's coordinates).
Eigen::Vector3d compensate_target(const CompensateOptions& o, const Config& cal, const Config& ctl, const Eigen::Vector3d& Q,
                                  const Eigen::Vector3d& frame, long ln, CompensationCounts& sum, Sag sag) {
  Eigen::Vector3d aim;
  double sag_mm = 0.0;
  const Status aimed = aim_of(cal.model.geometry, sag, Q, aim, sag_mm);
  const CompensationResult c = aimed == Status::ok ? compensate_point(ctl.model.geometry, cal.model.geometry, aim) : CompensationResult{};
  if (sag_mm > sum.largest_sag) sum.largest_sag = sag_mm, sum.largest_sag_line = ln;
  if (aimed != Status::ok)
    throw KinematicsError(format("compensate: %s:%ld: the target (%.4f, %.4f, %.4f) mm: its sag cannot be compensated (%s)", o.program.c_str(),
                                 ln, Q[0] - frame[0], Q[1] - frame[1], Q[2] - frame[2], std::string(to_string(aimed)).c_str()));
  if (c.status != Status::ok) {
    // Why, in the machine's terms: the calibrated machine's own inverse kinematics of the target.
    const InverseResult<double> reach = inverse_kinematics(cal.model.geometry, Q);
    std::string why = reach.status == Status::out_of_stroke
                          ? "out of stroke: " + out_of_stroke_rods(reach.rods, reach.in_stroke) +
                                format(" (stroke [%g, %g] mm)", cal.model.geometry.stroke_min, cal.model.geometry.stroke_max)
                      : reach.status == Status::ok
                          ? (c.status == Status::out_of_stroke ? "the calibrated machine reaches it only outside its stroke"
                                                               : "the correction did not converge (" + std::string(to_string(c.status)) + ")")
                          : "unreachable (" + std::string(to_string(reach.status)) + ")";
    // A program written in work coordinates read as machine coordinates: its points near the origin.
    if (!o.work_offset && Q.norm() <= 0.5 * cal.model.geometry.stroke_min)
      why += "; the program's points lie near the origin: in work coordinates? (G54 with --work-offset X,Y,Z, the origin in the machine frame)";
    throw KinematicsError(format("compensate: %s:%ld: the target (%.4f, %.4f, %.4f) mm cannot be compensated: %s", o.program.c_str(), ln,
                                 Q[0] - frame[0], Q[1] - frame[1], Q[2] - frame[2], why.c_str()));
  }
  const double d = (c.commanded_point - Q).norm();
  ++sum.points;
  sum.sum_sq += d * d;
  sum.max_iterations = std::max(sum.max_iterations, c.iterations);
  if (d > sum.largest) sum.largest = d, sum.largest_line = ln;
  // What the compensated machine still misses there: the calibration's U_y at the target.
  const InverseResult<double> ik = inverse_kinematics(cal.model.geometry, Q);
  Eigen::Matrix3d U = model_sensitivity(cal, ik.trig, ik.pose.z, ik.rods, format("compensate: line %ld", ln)).U_y;
  // With the sag corrected, what remains of it is its uncertainty (the springs' and loads' tolerances).
  if (sag != nullptr) U += deflection_covariance(*sag, cal.model.geometry, aim);
  const double u = std::sqrt(std::max(largest_eigenvalue_symmetric3(U), 0.0));
  if (u > sum.worst_u) sum.worst_u = u, sum.worst_u_line = ln, sum.worst_u_at = Q - frame;
  return c.commanded_point;
}

}  // namespace

namespace {

/// The options' bounds and combinations (a program or a table, and what goes with each).
void check_compensate_options(const CompensateOptions& o) {
  check_member("--format", o.format, members::path_formats);
  check_bounds("--chord", o.chord, bounds::chord);
  check_bounds("--densify", o.densify, bounds::densify);
  check_bounds("--coverage-factor", o.coverage_factor, bounds::coverage_factor);
  check_bounds("--threads", o.threads, bounds::threads);
  if (o.calibration.empty()) throw UsageError("compensate: --calibration CAL.yaml is required (a config written by calibrate --out)");
  if (!o.table.empty()) {
    if (!o.program.empty() || !o.out.empty()) throw UsageError("compensate: --table writes a table instead of a program: give no program and no --out");
    if (!o.tool_table.empty()) throw UsageError("compensate: --tool-table is for a program's G43; a table is made for the calibration's own tool");
    if (!o.temperatures.empty() && !o.temperature.empty())
      throw UsageError("compensate: --temperatures makes one table a temperature; --temperature one table at one: give one of them");
  } else {
    if (o.step > 0.0 || o.max_error_um > 0.0 || !o.temperatures.empty())
      throw UsageError("compensate: --step, --max-error and --temperatures are for --table");
    if (o.program.empty() || o.program == "-") throw UsageError("compensate: give the program as a file (G-code or CSV), or --table FILE");
    if (o.out.empty()) throw UsageError("compensate: --out FILE is required (the compensated program)");
  }
}

}  // namespace

CompensateSummary compute(const CompensateOptions& o) {
  check_compensate_options(o);
  const Config reference = load_config_file(o.calibration);
  const Config ctl = controller_config(o, reference);
  require_same_machine(ctl.model.geometry, reference.model.geometry, o.calibration, ctl.source);
  const AtTemperature hot = at_temperature(reference, o.temperature, "compensate");  // the machine as it is now
  const Config& cal = hot.config;
  Sag sag = nullptr;
  if (o.deflection) {
    if (!ctl.stiffness || !ctl.stiffness->loads)
      throw UsageError("compensate: --deflection needs the springs and the loads: " + ctl.source +
                       " (the controller's config) has no stiffness and loads sections (docs/config.md, \"Stiffness and loads\")");
    sag = &*ctl.stiffness;
  }
  if (!o.table.empty())
    return o.temperatures.empty() ? compensation_table(o, cal, ctl, sag, hot.readings)
                                  : compensation_tables_over_temperature(o, reference, ctl, sag);

  PathReaderOptions ro;
  ro.format = path_format(o.format, o.program, "compensate");
  const bool gcode = ro.format == PathFormat::gcode;
  if (!gcode && o.densify > 0.0) throw UsageError("compensate: --densify: a CSV's points are the program; it applies to G-code");
  ro.densify = o.densify;
  ro.chord_tolerance = o.chord;
  ro.prefix = "compensate: ";
  if (o.work_offset) set_work_offset(ro, *o.work_offset, "compensate");
  const std::unique_ptr<ToolTable> tools = tool_table_of(o.tool_table, "compensate");
  if (tools && !gcode) throw UsageError("compensate: --tool-table: a CSV program has no G43; it applies to G-code");
  ro.tool_table = tools.get();
  // Both machines with the tool in force at each point (G43's, the module's rule).
  ToolConfigs cal_tools(cal, reference, o.temperature, "compensate"), ctl_tools(ctl, ctl, "", "compensate");
  Eigen::Vector3d offset(ro.work_offset[0], ro.work_offset[1], ro.work_offset[2]);  // G54's origin in effect (G10 moves it)
  std::size_t offset_change = 0;

  // Two readers of the program: the points (PathReader: arcs, increments, units, offsets) and its
  // lines as written (to keep their other words and comments).
  const auto open = [&] {
    std::FILE* f = std::fopen(o.program.c_str(), "rb");
    if (f == nullptr) throw UsageError("compensate: cannot read '" + o.program + "': " + std::strerror(errno));
    return std::unique_ptr<std::FILE, int (*)(std::FILE*)>(f, std::fclose);
  };
  const auto points_file = open(), lines_file = open();
  PathReader reader(points_file.get(), o.program, ro);
  LineReader lines(lines_file.get(), o.program, ro.max_line, "compensate: ");
  std::vector<PathPoint> chunk;
  std::size_t next = 0;
  bool more = true;
  const auto pull = [&]() -> const PathPoint* {  // the next point, or none at the end
    while (next >= chunk.size()) {
      if (!more) return nullptr;
      more = reader.next(chunk, 4096);
      next = 0;
      if (chunk.empty() && !more) return nullptr;
    }
    return &chunk[next];
  };

  const std::string cal_sha = sha256_hex(whole_file(o.calibration, "the calibration"));
  AtomicFile file(o.out);
  std::string text;
  CompensationCounts sum;
  ProgramRewriter rewriter(
      gcode, format("(tricept-unc compensate: for the calibrated machine %s, sha256 %s%s)\n", o.calibration.c_str(), cal_sha.c_str(),
                    temperature_note(hot.readings).c_str()) +
                 format("(controller kinematics: %s; arcs as chords within %g mm%s)\n", ctl.source.c_str(), o.chord,
                        o.densify > 0.0 ? format(", moves split every %g mm", o.densify).c_str() : "") +
                 "G21 G90 (the compensated coordinates: absolute, mm)\n");
  double unit_mm = 1.0;  // the program's length unit (G20, G21), for its kept words
  std::string_view raw;
  std::vector<RewrittenPoint> compensated;  // the line's Q_c in its frame
  while (lines.next(raw)) {
    throw_if_cancelled(o.cancel);
    const long ln = lines.line();
    (void)pull();  // the reader past this line: its G10 seen
    for (const auto& ch = reader.offset_changes(); offset_change < ch.size() && ch[offset_change].line <= ln; ++offset_change)
      offset = Eigen::Vector3d(ch[offset_change].offset[0], ch[offset_change].offset[1], ch[offset_change].offset[2]);
    // The line taken apart once: its words for the output, G53 for its points' frame.
    const GcodeLineWords g = gcode ? split_gcode(raw, unit_mm) : GcodeLineWords{};
    const Eigen::Vector3d frame = g.g53 ? Eigen::Vector3d::Zero() : offset;  // machine -> the line's frame
    compensated.clear();
    for (const PathPoint* p = pull(); p != nullptr && p->line == ln; p = (++next, pull()))
      compensated.push_back({compensate_target(o, cal_tools.at(p->tool_length), ctl_tools.at(p->tool_length), Eigen::Vector3d(p->x, p->y, p->z),
                                               frame, ln, sum, sag) - frame,
                             p->rapid});
    if (rewriter.append(raw, g, offset, compensated, text)) ++sum.lines;
    if (text.size() > (1 << 20)) {
      file.write(text);
      text.clear();
    }
  }
  if (sum.points == 0) throw UsageError("compensate: " + o.program + ": no points to compensate");
  file.write(text);
  file.commit();

  CompensateSummary out;
  out.calibration = o.calibration;
  out.calibration_sha256 = cal_sha;
  out.controller = ctl.source;
  out.coverage_factor = o.coverage_factor;
  out.deflection = sag != nullptr;
  out.program = o.program;
  out.out = o.out;
  out.counts = sum;
  out.temperatures = hot.readings;
  return out;
}

nlohmann::ordered_json to_json(const CompensateSummary& s) {
  nlohmann::ordered_json j;
  j["command"] = "compensate";
  if (s.table) {
    j["table"] = s.table_file;
    j["calibration"] = s.calibration;
    j["controller"] = s.controller;
    if (!s.temperatures.empty()) j["temperature"] = temperature_json(s.temperatures);
    j["nodes_per_side"] = s.nodes_per_side;
    j["spacing_mm"] = s.spacing_mm;
    j["interpolation_error_mm"] = s.interpolation_error_mm;
    if (!s.table_temperatures.empty()) {
      j["temperatures_C"] = s.table_temperatures;
      j["spatial_interpolation_error_mm"] = s.spatial_error_mm;
      j["temperature_interpolation_error_mm"] = s.temperature_error_mm;
    }
    j["largest_correction_mm"] = s.largest_correction_mm;
    if (s.deflection) j["deflection"] = {{"compensated", true}, {"largest_mm", s.counts.largest_sag}};
    return j;
  }
  const CompensationCounts& sum = s.counts;
  const double k = s.coverage_factor;
  j["program"] = s.program;
  j["calibration"] = s.calibration;
  j["calibration_sha256"] = s.calibration_sha256;
  j["controller"] = s.controller;
  if (!s.temperatures.empty()) j["temperature"] = temperature_json(s.temperatures);
  j["out"] = s.out;
  j["points"] = sum.points;
  j["lines"] = sum.lines;
  j["correction_mm"] = {{"largest", sum.largest}, {"largest_line", sum.largest_line}, {"rms", s.rms()}};
  j["newton_iterations_max"] = sum.max_iterations;
  if (s.deflection) j["deflection"] = {{"compensated", true}, {"largest_mm", sum.largest_sag}, {"largest_line", sum.largest_sag_line}};
  j["remaining"] = {{"coverage_factor", k},
                    {"sqrt_lambda_max_mm", sum.worst_u},
                    {"expanded_mm", k * sum.worst_u},
                    {"line", sum.worst_u_line},
                    {"at", to_json_vector(sum.worst_u_at)}};
  return j;
}

std::string to_text(const CompensateSummary& s) {
  if (s.table && !s.table_temperatures.empty()) {
    const int n = s.nodes_per_side;
    std::string temps;
    for (double t : s.table_temperatures) temps += (temps.empty() ? "" : ", ") + format("%g", t);
    return format("compensate: %zu tables of %dx%dx%d (spacing %.4f mm) at %s degC over the cube of %s written to %s; largest correction "
                  "%.4f um\ninterpolation errs at most %.6f um at those temperatures (trilinear, on the grid twice as fine) and %.6f um "
                  "between them (linear in T, at each interval's middle)\n",
                  s.table_temperatures.size(), n, n, n, s.spacing_mm, temps.c_str(), s.calibration.c_str(), s.table_file.c_str(),
                  1e3 * s.largest_correction_mm, 1e3 * s.spatial_error_mm, 1e3 * s.temperature_error_mm) +
           (s.deflection ? format("with the sag under the controller config's loads: at most %.4f um of it in the corrections\n",
                                  1e3 * s.counts.largest_sag)
                         : std::string());
  }
  if (s.table) {
    const int n = s.nodes_per_side;
    return format("compensate: a %dx%dx%d table (spacing %.4f mm) over the cube of %s written to %s; largest correction %.4f um; "
                  "trilinear interpolation errs at most %.6f um (checked at the %d points of the grid twice as fine between the nodes)\n",
                  n, n, n, s.spacing_mm, s.calibration.c_str(), s.table_file.c_str(), 1e3 * s.largest_correction_mm,
                  1e3 * s.interpolation_error_mm, (2 * n - 1) * (2 * n - 1) * (2 * n - 1) - n * n * n) +
           (s.deflection ? format("with the sag under the controller config's loads: at most %.4f um of it in the corrections\n",
                                  1e3 * s.counts.largest_sag)
                         : std::string());
  }
  const CompensationCounts& sum = s.counts;
  const double k = s.coverage_factor;
  std::string t = format("compensate: %ld points on %ld lines of %s corrected for %s (controller: %s), written to %s\n", sum.points,
                         sum.lines, s.program.c_str(), s.calibration.c_str(), s.controller.c_str(), s.out.c_str());
  t += format("correction |Q_c - Q|: largest %.4f um (line %ld), RMS %.4f um; Newton converged to 1e-9 mm in at most %d iterations\n",
              1e3 * sum.largest, sum.largest_line, 1e3 * s.rms(), sum.max_iterations);
  if (s.deflection)
    t += format("with the sag under the controller config's loads (--deflection): its largest %.4f um (line %ld) in the corrections, "
                "its uncertainty in what remains\n",
                1e3 * sum.largest_sag, sum.largest_sag_line);
  t += format("what the compensated machine still misses (the calibration's uncertainty): at most sqrt(lambda_max(U_y)) = %.4f um, "
              "U = %.4f um (k = %g), at line %ld (%.4f, %.4f, %.4f) mm\n",
              1e3 * sum.worst_u, 1e3 * k * sum.worst_u, k, sum.worst_u_line, sum.worst_u_at[0], sum.worst_u_at[1], sum.worst_u_at[2]);
  return t;
}

Result compensate(const CompensateOptions& o) {
  const CompensateSummary s = compute(o);
  Result out = rendered(s, o.json);
  return out;
}

}  // namespace tricept::app
