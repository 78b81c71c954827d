#pragma once
/// \file
/// The application layer: each analysis of tricept as a function from its typed options and a
/// config to its result (one file each, src/app/NAME.cpp). No command-line types and no global
/// state: each long analysis polls its own cancellation token, its options' `cancel`. Left null,
/// it is the process's interrupt flag (io/interrupt.hpp), which SIGINT and SIGTERM set: a signal
/// is delivered to the process, and its handler can do no more than set a static atomic, so the
/// command line stops there. The Python module gives every call a token of its own (SIGINT sets
/// the main thread's call's; a tricept.Cancel sets another's), so one analysis stops alone.
/// The command line (src/cli), the Python module (src/python) and the report (src/report)
/// are three fronts that build these options and call these functions.
///
/// Every analysis checks its own options (`check_bounds`, `check_member`: the words the command
/// line's validators print too, from the same bounds), so a caller that skips the command line
/// gets the same refusals.

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "io/config.hpp"
#include "io/errors.hpp"
#include "io/measurements.hpp"
#include "app/option_text.hpp"

namespace tricept::app {

/// What an analysis returns.
struct Result {
  int exit_code = kExitOk;          ///< the command line's exit code (docs/cli.md, "Exit codes")
  nlohmann::ordered_json document;  ///< with `json`: the result document (the command line's --json)
  std::string text;                 ///< without `json`: the result as the command line's table
  std::string log;                  ///< a summary for stderr, as is (path's, whose stdout holds the rows)
  std::vector<std::string> warnings;  ///< one line each, for stderr (the command line prefixes its name)
};

/// `r` with its exit code: `return finish(result, kExitOk);`.
inline Result finish(Result& r, int exit_code) {
  r.exit_code = exit_code;
  return std::move(r);
}

/// A typed result as the command line prints it: its document with --json, else its table
/// (`to_json`, `to_text` of the analysis' summary, app/NAME.hpp).
template <class Summary>
Result rendered(const Summary& s, bool json) {
  Result r;
  if (json)
    r.document = to_json(s);
  else
    r.text = to_text(s);
  return r;
}

/// An option's closed range [lo, hi].
struct Bounds {
  double lo, hi;
};

/// The bounds of the analyses' numeric options: the command line's validators and the analyses'
/// own checks read them here.
namespace bounds {
inline constexpr Bounds threads{0, 1024};
inline constexpr Bounds rays{2, 400};             ///< sweep, maps --grid
inline constexpr Bounds ray_samples{2, 1024};     ///< sweep, maps --samples
inline constexpr Bounds face_grid{2, 1024};
inline constexpr Bounds budget_grid{2, 101};
inline constexpr Bounds probability{0.5, 0.9999};
inline constexpr Bounds mc_trials{2, 100'000'000};
inline constexpr Bounds mc_digits{1, 4};
inline constexpr Bounds certify_tolerance{1e-9, 0.5};
inline constexpr Bounds design_top{0, 1000000};
inline constexpr Bounds table_step{1e-3, 1e6};
inline constexpr Bounds iso_plane{1, 6};
inline constexpr Bounds iso_cycles{2, 100000};
inline constexpr Bounds simulate_iso_cycles{0, 100000};  ///< 0: the standard's (ISO 9283: 30, ISO 230-2: 5)
inline constexpr Bounds iso_machines{1, 10000000};
inline constexpr Bounds iso_bootstrap{100, 1000000};
inline constexpr Bounds iso_spec{0.0, 1e9};
inline constexpr Bounds instrument_um{0.0, 1e6};
inline constexpr Bounds iso230_targets{2, 10000};
inline constexpr Bounds iso230_length{0.0, 1e6};   ///< 0: the test cube's side
inline constexpr Bounds iso230_4_radius{0.0, 1e5};  ///< 0: the test cube's half side
inline constexpr Bounds iso230_4_points{8, 100000};
inline constexpr Bounds feed{0.0, 1e7};             ///< [mm/min]; 0: quasi-static
inline constexpr Bounds table_error{1e-6, 1e6};
inline constexpr Bounds cube_certify_tolerance{1e-6, 1000.0};
inline constexpr Bounds tracker_k{0.5, 10.0};
inline constexpr Bounds holdout{0.0, 0.5};          ///< calibrate --holdout: the share held out (0: none)
inline constexpr Bounds temperature{-273.15, 1000.0};
inline constexpr Bounds rank_tolerance{1e-15, 0.1};
inline constexpr Bounds min_singular_value{0.0, 1e6};
inline constexpr Bounds simulate_poses{1, 10'000'000};
inline constexpr Bounds noise{1e-9, 100.0};       ///< simulate --noise, plan --sigma [mm]
inline constexpr Bounds outliers{0.0, 1.0};
inline constexpr Bounds path_tolerance{0.0, 1e9};
inline constexpr Bounds densify{0.0, 1e9};
inline constexpr Bounds chord{1e-6, 100.0};
inline constexpr Bounds path_k{0.0, 100.0};
inline constexpr Bounds coverage_factor{0.1, 10.0};  ///< point, sweep, compensate -k (k = 10: a normal coverage of 1 - 1.5e-23)
inline constexpr Bounds plan_poses{1, 100000};
inline constexpr Bounds plan_candidates{1, 1000000};
inline constexpr Bounds random_plans{0, 100000};
inline constexpr Bounds report_mc_trials{1000, 10000000};
inline constexpr Bounds stiffness_grid{2, 101};  ///< stiffness --cube: points per side before the polish
inline constexpr Bounds history_record{1, 9e15};
inline constexpr Bounds history_alpha{1e-9, 0.5};  ///< history trend --alpha: the tests' significance level
inline constexpr Bounds history_spec{1e-6, 1e9};   ///< history trend --spec-um [um]
}  // namespace bounds

/// "Value TEXT not in range [LO, HI]" (the bounds in their shortest exact form), or "" inside.
std::string range_violation(const std::string& text, double value, Bounds b);
/// Throws UsageError "FLAG: Value V not in range [LO, HI]" when `value` is outside (or NaN).
void check_bounds(const char* flag, double value, Bounds b);
/// "Value TEXT must be positive and finite", or "" when it is.
std::string positivity_violation(const std::string& text, double value);
/// Throws UsageError "FLAG: Value V must be positive and finite" unless it is.
void check_positive(const char* flag, double value);
/// Throws UsageError "FLAG: VALUE not in {A,B,...}" unless `value` is one of `members`.
void check_member(const char* flag, const std::string& value, const std::vector<std::string>& members);
/// Throws UsageError "COMMAND: NAME 'V' is not a finite number" for a coordinate that is not.
void check_finite(const Eigen::Vector3d& v, const std::string& command, const std::array<const char*, 3>& names);

/// The choices of the string options (the command line's IsMember and the analyses' checks).
namespace members {
inline const std::vector<std::string> frames{"machine", "instrument"};
inline const std::vector<std::string> points_units{"mm", "m", "in", "um"};
inline const std::vector<std::string> path_formats{"auto", "csv", "gcode"};
inline const std::vector<std::string> iso_cubes{"largest", "config"};
inline const std::vector<std::string> iso230_axes{"x", "y", "z"};
inline const std::vector<std::string> iso_loads{"gravity", "all", "none"};
inline const std::vector<std::string> iso_decisions{"guard", "simple"};
inline const std::vector<std::string> circle_planes{"xy", "yz", "zx"};
inline const std::vector<std::string> plan_criteria{"D", "A", "E", "O1", "O2", "O3", "O4", "G"};
inline const std::vector<std::string> sweep_methods{"direct", "base", "both", "auto"};
inline const std::vector<std::string> history_formats{"csv", "json"};
}  // namespace members

/// `ik`: the pose and rod lengths of an end point.
struct IkOptions {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< Q [mm], fixed frame
  /// --temperature: "T" [degC] for every thermal input, or "NAME=T,..." (app/temperature.hpp):
  /// the machine at the measured temperature, its sensor's uncertainty in place of the range.
  std::string temperature;
  bool json = false;
};
Result ik(const Config& config, const IkOptions& o);

/// `fk`: the pose and end point of commanded rod lengths.
struct FkOptions {
  Eigen::Vector3d rods = Eigen::Vector3d::Zero();  ///< A0, A1, A-1 [mm], commanded
  /// --temperature: "T" [degC] for every thermal input, or "NAME=T,..." (app/temperature.hpp):
  /// the machine at the measured temperature, its sensor's uncertainty in place of the range.
  std::string temperature;
  bool json = false;
};
Result fk(const Config& config, const FkOptions& o);

/// `point`: sensitivity A, U_y = A U_x A^T (eqs. 20-22), u, U = k u, the coverage ellipsoid.
struct PointOptions {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< Q [mm]
  /// --temperature: "T" [degC] for every thermal input, or "NAME=T,..." (app/temperature.hpp):
  /// the machine at the measured temperature, its sensor's uncertainty in place of the range.
  std::string temperature;
  double coverage_factor = 2.0;
  double coverage_probability = 0.0;  ///< 0: use coverage_factor; else k = k_p of the normal
  double ellipsoid_probability = 0.95;
  bool json = false;
};
Result point(const Config& config, const PointOptions& o);

/// `sweep`: the extrema of U_y over the cube along rays of fixed (alpha, beta) (eq. 24).
struct SweepAnalysisOptions {
  std::string method = "auto";  ///< direct, base, both, auto
  /// --temperature: "T" [degC] for every thermal input, or "NAME=T,..." (app/temperature.hpp):
  /// the machine at the measured temperature, its sensor's uncertainty in place of the range.
  std::string temperature;
  double coverage_factor = 2.0;  ///< k of the expanded uncertainty U = k sqrt(lambda_max)
  /// > 0: the verdict U = k max sqrt(lambda_max) <= spec_um over the cube [um] (exit 3 above it)
  double spec_um = 0.0;
  int grid = 48;
  int samples = 16;
  int threads = 0;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result sweep(const Config& config, const SweepAnalysisOptions& o);

/// `maps`: influence maps over (alpha, beta) and the largest uncertainty on the cube's faces,
/// written into a folder (CSV, PNG).
struct MapsOptions {
  std::string out;
  int grid = 40;
  int samples = 16;
  int face_grid = 41;
  /// Interior slices of the cube, (axis x, y or z, its value [mm]) each: a face_grid^2 map of
  /// sqrt(lambda_max) each (largest_uncertainty_slice_z750.csv, .png)
  NamedNumbers slice;
  int threads = 0;
  bool no_plots = false;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result maps(const Config& config, const MapsOptions& o);

/// `cube`: the largest axis-aligned cube in the workspace, or the check of the config's cube.
struct CubeOptions {
  bool check = false;
  bool certify = false;             ///< also a certified upper bound on the largest cube's side
  double certify_tolerance = 0.01;  ///< [mm]: the bound at most this above the side attained
  int threads = 0;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result cube(const Config& config, const CubeOptions& o);

/// `mc`: Monte Carlo (JCGM 101) at a point or over the cube, and the GUM's validation.
struct McOptions {
  std::optional<Eigen::Vector3d> point;  ///< Q [mm], or none with `cube`
  /// --temperature, as point's.
  std::string temperature;
  bool cube = false;
  long trials = 0;  ///< 0: adaptive (JCGM 101 7.9)
  std::uint64_t seed = 1;
  double probability = 0.95;
  int digits = 2;
  int threads = 0;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result mc(const Config& config, const McOptions& o);

/// `budget`: each input's contribution to u^2 at a point, or its share's range over the cube.
struct BudgetOptions {
  std::optional<Eigen::Vector3d> point;  ///< Q [mm], or none with `cube`
  /// --temperature, as point's.
  std::string temperature;
  bool cube = false;
  int grid = 11;
  /// (input, its new tolerance in its unit): the budget of the config with these inputs'
  /// tolerances changed, and the worst case before and after (at the point, or the sweep's over
  /// the cube); the config unchanged.
  NamedNumbers tighten;
  bool json = false;
};
Result budget(const Config& config, const BudgetOptions& o);

/// `stiffness`: the stiffness of the machine at a point (the 6x6 at the tool point, the
/// translational compliance and stiffness), the deflection under the config's loads and its
/// uncertainty from the springs' and loads' tolerances; or over the cube, the smallest
/// translational stiffness and the largest deflection, each a converged extremum (docs/stiffness.md).
struct StiffnessOptions {
  std::optional<Eigen::Vector3d> point;  ///< Q [mm], or none with `cube`
  bool cube = false;
  int grid = 9;  ///< cube: points per side of the grid the polish starts from
  int threads = 0;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result stiffness(const Config& config, const StiffnessOptions& o);

/// `certify`: certified bounds of U_y and sqrt(lambda_max) over the cube (interval branch and bound).
struct CertifyAnalysisOptions {
  double tolerance = 1e-3;
  double coverage_factor = 2.0;  ///< k of U = k sqrt(lambda_max), printed beside the bound
  /// > 0: the proved verdict on U = k sqrt(lambda_max) <= spec_um [um]: pass when the certified
  /// bound is within it, fail when the attained value exceeds it, else undecided (exit 3)
  double spec_um = 0.0;
  int threads = 0;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result certify(const Config& config, const CertifyAnalysisOptions& o);

/// `calibrate`: the machine's deviations identified from tool-point measurements.
struct CalibrateOptions {
  std::string measurements;  ///< a CSV, or "-" for stdin
  std::string params = "auto";
  bool prior = false;
  std::string loss = "none";
  std::string out;
  MeasurementFrame frame = MeasurementFrame::machine;  ///< the measured points' frame
  std::optional<InstrumentModel> instrument;  ///< a + b * distance [um, um/m] where the file gives no uncertainty
  TrackerOptions tracker;
  std::string poses, points;       ///< separate files joined on their ids (instead of `measurements`)
  LengthUnit points_unit = LengthUnit::mm;  ///< the points', their uncertainties' and the tracker station's unit
  /// Instead of files: the measurements as a table of numbers with a file's columns (Python's
  /// arrays); not an option of the command line.
  std::optional<CsvTable> table;
  double reference_temperature = 20.0;  ///< [degC]: a line's T less this is its dT
  double rank_tolerance = 1e-6;
  double min_singular_value = 1.0;
  /// Write `out` even from a fit that fails its checks (chi-square, a deviation beyond 5 prior
  /// standard uncertainties, temperatures outside the config's range); its header says so.
  bool force = false;
  /// > 0: hold out this share of the measurements (every 1/holdout-th, evenly spread: line k is
  /// held out when floor((k + 1) h) > floor(k h)), fit the rest, and check the calibration on
  /// them (`validate`'s check); an understated uncertainty there is a failed check.
  double holdout = 0.0;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result calibrate(const Config& config, const CalibrateOptions& o);

/// `validate CAL.yaml MEAS.csv`: a calibrated config checked on measurements it was not fitted
/// to (app/measurement_input.hpp's `validate_calibration`): the same files and options as
/// calibrate's; in the instrument frame with the registration known (`registration`).
struct ValidateOptions {
  std::string calibration;
  std::string measurements;
  std::string poses, points;
  LengthUnit points_unit = LengthUnit::mm;
  std::optional<CsvTable> table;  ///< as calibrate's
  std::optional<InstrumentModel> instrument;
  TrackerOptions tracker;
  MeasurementFrame frame = MeasurementFrame::machine;
  std::optional<Registration> registration;  ///< with frame instrument: the instrument's pose, known
  double reference_temperature = 20.0;
  bool json = false;
};
Result validate(const ValidateOptions& o);

/// `simulate`: synthetic measurements of a true machine, as a CSV: written to `out`, or the
/// result's text when `out` is empty or "-".
struct SimulateOptions {
  std::string truth;
  int poses = 0;
  std::string plan;
  double noise = 0.002;  ///< [mm]: the project's one default instrument noise (plan's --sigma too)
  double outliers = 0.0;
  std::uint64_t seed = 1;
  MeasurementFrame frame = MeasurementFrame::machine;
  std::optional<Registration> registration;  ///< with frame instrument: the instrument's pose (none: zero)
  TrackerOptions tracker;
  std::optional<Eigen::Vector2d> temperature_range;  ///< T1, T2 [degC]: each pose's temperature uniform in it
  double reference_temperature = 20.0;  ///< [degC]
  /// ISO 9283 cycles instead of calibration poses: the test poses P1-P5 of the nominal config's
  /// test cube (`iso_cube`, `iso_plane`, as `iso9283`), visited `iso_cycles` times.
  bool iso9283 = false;
  int iso_cycles = 0;  ///< 0: the standard's, 30 (ISO 9283) or 5 (ISO 230-2)
  std::string iso_cube = "largest";
  int iso_plane = 1;
  /// An ISO 230-4 circular test instead (simulate --iso230-4): the truth driven around the
  /// circle (as iso230-4's: its centre, radius, plane, points, feed and gains), both directions,
  /// --noise the ballbar's reading noise; the CSV iso230-4 --evaluate reads.
  bool iso230_4 = false;
  /// An ISO 230-2 test instead (simulate --iso230-2): the truth along the line (as iso230-2's:
  /// `axis`, `through`, `length`, `targets`, `iso_cycles` approaches each way, the test cube
  /// `iso_cube`), its per-move inputs drawn at every approach, --noise the interferometer's
  /// along the line; the CSV iso230-2 --evaluate reads.
  bool iso230_2 = false;
  std::string axis = "x";
  std::optional<Eigen::Vector3d> through;
  double length = 0.0;
  int targets = 5;
  std::optional<Eigen::Vector3d> ballbar_centre;
  double ballbar_radius = 0.0;
  std::string circle_plane = "xy";
  int ballbar_points = 720;
  double feed = 0.0;  ///< [mm/min]
  std::optional<Eigen::Vector3d> servo_gain;  ///< [1/s]
  std::string out;
};
Result simulate(const Config& nominal, const SimulateOptions& o);

/// `plan`: the poses to measure for a calibration.
struct PlanAnalysisOptions {
  int poses = 0;
  int candidates = 2000;
  std::string criterion = "D";
  double sigma = 0.002;  ///< [mm]: as simulate's --noise
  std::uint64_t seed = 1;
  int random_plans = 20;
  MeasurementFrame frame = MeasurementFrame::machine;  ///< instrument: the registration in the information matrix
  std::string out;
  bool json = false;
};
Result plan(const Config& config, const PlanAnalysisOptions& o);

/// `path`: the uncertainty at every point of a toolpath. The rows (CSV) go to `out`, or to
/// `rows` when `out` is empty or "-"; the summary is the result (JSON) or its log (text).
struct PathOptions {
  std::string input;            ///< a file, or "-" for stdin
  /// --temperature, as point's: U along the path with the temperature measured.
  std::string temperature;
  std::string format = "auto";  ///< csv, gcode, or auto (by the file's extension)
  double tolerance_um = 0.0;    ///< > 0: flag points whose expanded U exceeds it [um]
  double densify = 0.0;         ///< > 0: points at most this far apart along each segment [mm]
  double chord = 0.01;          ///< arcs' chord tolerance [mm]
  /// The program's origin (G54's work offset) in the machine's fixed frame [mm], added to every
  /// point; none: G-code that selects G54 is refused.
  std::optional<Eigen::Vector3d> work_offset;
  /// LinuxCNC's tool table (mm), for G43 Hn / G49: each point judged with the tool in force, the
  /// machine's tool vector lengthened along its axis (io/tool_table.hpp); empty: G43 refused.
  std::string tool_table;
  double coverage_factor = 2.0; ///< k of U = k sqrt(lambda_max)
  /// G-code: the points of rapid moves (G0) are not judged; a rapid's end point is, when a feed
  /// move starts from it (it is where the cut begins).
  bool skip_rapids = false;
  /// One row a program line (its points' worst U, counts) instead of one a point.
  bool by_line = false;
  std::string out;              ///< the CSV; empty or "-": `rows`
  int threads = 0;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
/// Receives streamed output (path's rows, simulate's CSV) as it is made.
using Sink = std::function<void(const std::string&)>;
Result path(const Config& config, const PathOptions& o, const Sink& rows);

/// `compensate`: a program corrected for a calibrated machine whose controller keeps its nominal
/// kinematics (docs/controller.md).
struct CompensateOptions {
  std::string program;          ///< G-code or a CSV of points (a file)
  std::string calibration;      ///< the calibrated config (`calibrate --out`)
  std::string controller;       ///< the controller's config; empty: the calibration's recorded nominal
  std::string out;              ///< the compensated program, written atomically
  std::string format = "auto";  ///< csv, gcode, or auto (by the extension)
  double chord = 0.001;         ///< arcs as chords within this [mm]
  double densify = 0.0;         ///< > 0 (G-code): moves split at most this far apart [mm]
  std::optional<Eigen::Vector3d> work_offset;  ///< G54's origin in the machine frame [mm]
  /// LinuxCNC's tool table (mm), for G43 Hn / G49: each target corrected for the tool in force,
  /// both machines' tool lengthened along its axis (the module's rule); the G43 words are kept.
  std::string tool_table;
  double coverage_factor = 2.0; ///< k of the remaining U = k sqrt(lambda_max)
  /// Also the sag: each target aimed at so that the calibrated machine, deflected there under the
  /// controller config's loads (its stiffness and loads sections), lands on it (docs/stiffness.md).
  bool deflection = false;
  /// --temperature, as point's: the calibrated machine at the measured temperature (its
  /// thermal inputs' expansion), which the compensation then corrects for.
  std::string temperature;
  /// Instead of a program: a volumetric compensation table over the calibration's cube, written
  /// to this CSV (x, y, z and the corrections dx, dy, dz on a regular grid).
  std::string table;
  double step = 0.0;            ///< the table's grid spacing [mm] (at most; the cube's side divides evenly)
  double max_error_um = 0.0;    ///< > 0: the step is chosen so that trilinear interpolation errs at most this [um]
  /// --table: one table a temperature [degC], increasing, interpolated linearly in T between
  /// them (the calibrated machine at each, as --temperature T); empty: one table.
  std::vector<double> temperatures;
  int threads = 0;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result compensate(const CompensateOptions& o);

/// `iso9283`: ISO 9283 pose accuracy and repeatability at the test cube's five poses, predicted
/// for machines built to the config, or evaluated from measured cycles (docs/acceptance.md).
struct Iso9283Options {
  std::string cube = "largest";  ///< the test cube: largest (ISO 9283 6.2) or config (workspace.cube)
  int plane = 1;                 ///< the measuring plane, 1-6 (iso9283_poses)
  int cycles = 30;
  int machines = 1000;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string evaluate;          ///< a CSV of measured cycles (pose,cycle,x,y,z; optionally cx,cy,cz commanded): evaluate it
  LengthUnit unit = LengthUnit::mm;  ///< the measured cycles' length unit
  MeasurementFrame frame = MeasurementFrame::machine;  ///< the measured points' frame (instrument: then `registration`)
  std::optional<Registration> registration;  ///< y = R(w) Q + t, known from elsewhere (e.g. the calibration)
  int bootstrap = 2000;          ///< resamples of the cycles for the measured figures' 95 % intervals
  double spec_ap_um = 0.0, spec_rp_um = 0.0;  ///< > 0: the acceptance verdict against them [um]
  /// The instrument's standard uncertainty of a measured coordinate [um]: each measured figure's
  /// expanded uncertainty U (k = 2) by Monte Carlo over it, and the decision's guard bands.
  double instrument_uncertainty_um = 0.0;
  /// The decision rule: guard (ISO 14253-1:2017's default: conformance proven at most spec - U,
  /// non-conformance proven beyond spec + U, else neither) or simple (the figure against the
  /// specification alone, U not considered: a simple acceptance the parties agreed).
  std::string decision = "guard";
  /// Or the instrument as a laser tracker's model (as calibrate's): each point's covariance at its
  /// pose, larger along the beam, in place of --instrument-uncertainty's u^2 I.
  TrackerOptions tracker;
  /// Which of the config's loads the predicted test is under (docs/stiffness.md): gravity (the
  /// masses: the machine's weight and the test's payload; nothing cuts in an acceptance test),
  /// all (the tool's force and moment too), none (the rigid machine). Without loads: the rigid one.
  std::string loads = "gravity";
  /// --temperature, as point's: the predicted test on the machine at the measured temperature.
  std::string temperature;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result iso9283(const Config& config, const Iso9283Options& o);

/// `iso230-2`: ISO 230-2 positioning accuracy and repeatability along a line parallel to an axis,
/// predicted for machines built to the config, or evaluated from measured deviations.
struct Iso230Options {
  std::string axis = "x";          ///< x, y or z: the line's direction
  std::optional<Eigen::Vector3d> through;  ///< a point of the line [mm] (none: the test cube's centre)
  std::string cube = "largest";    ///< the test cube (as iso9283's): the line's default point and length
  double length = 0.0;             ///< measured travel [mm], centred on the point; 0: the cube's side
  int targets = 5;                 ///< m targets, evenly spaced over the travel
  int cycles = 5;                  ///< n approaches of each target in each direction
  int machines = 1000;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string evaluate;            ///< a CSV of measured deviations: target,cycle,direction,deviation [mm]
  std::string loads = "gravity";   ///< the predicted test's loads, as iso9283's
  /// With --evaluate: the accepted A, E, M, R, B [um] (0: not judged), the instrument's standard
  /// uncertainty of a deviation [um] and the decision rule, as iso9283's.
  double spec_a_um = 0.0, spec_e_um = 0.0, spec_m_um = 0.0, spec_r_um = 0.0, spec_b_um = 0.0;
  double instrument_uncertainty_um = 0.0;
  std::string decision = "guard";
  /// --temperature, as point's: the predicted test on the machine at the measured temperature.
  std::string temperature;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result iso230_2(const Config& config, const Iso230Options& o);

/// `iso230-4`: ISO 230-4's circular test (the double ballbar), predicted for machines built to
/// the config, or evaluated from a measured test's radial deviations.
struct Iso230_4Options {
  std::optional<Eigen::Vector3d> centre;  ///< the ballbar's pivot [mm] (none: the test cube's centre)
  double radius = 0.0;             ///< R [mm], the ballbar's length; 0: the test cube's half side (predicting)
  std::string plane = "xy";        ///< xy, yz or zx
  std::string cube = "largest";    ///< the test cube (as iso9283's): the default centre and radius
  int points = 720;                ///< N, points a revolution in each direction
  double feed = 0.0;               ///< [mm/min]: with servo_gain, the rods' loops at this feed; 0: quasi-static
  std::optional<Eigen::Vector3d> servo_gain;  ///< K_1, K_2, K_3 [1/s]: the rods' position-loop gains
  int machines = 1000;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string evaluate;            ///< a CSV of a measured test: direction,angle,deviation
  LengthUnit unit = LengthUnit::um;  ///< the measured deviations' unit
  std::string loads = "gravity";   ///< the predicted test's loads, as iso9283's
  /// With --evaluate: the accepted G (each direction's) and G(b) [um] (0: not judged), the
  /// decision rule, as iso230-2's. The instrument's standard uncertainty of a reading [um]: with
  /// --evaluate each figure's U (k = 2); predicting, added to every reading (what will be measured).
  double spec_g_um = 0.0, spec_gb_um = 0.0;
  double instrument_uncertainty_um = 0.0;
  std::string decision = "guard";
  /// --temperature, as point's: the predicted test on the machine at the measured temperature.
  std::string temperature;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result iso230_4(const Config& config, const Iso230_4Options& o);

/// `report`: one self-contained HTML page of the whole analysis (and a PDF).
struct ReportOptions {
  std::string out;              ///< the HTML page
  std::string calibration;      ///< a `calibrate --json` document to report on
  bool certify = false;
  double certify_tolerance = 1e-3;
  long mc_trials = 100000;      ///< Monte Carlo trials a point
  double tolerance_um = 0.0;    ///< > 0: the summary judges U = 2 sqrt(lambda_max) over the cube against it [um]
  std::string pdf;              ///< also print the page to this PDF (headless Chromium)
  std::string iso9283;          ///< measured ISO 9283 cycles (pose,cycle,x,y,z): beside the prediction
  /// > 0: the acceptance verdict against AP_P <= spec_ap_um and RP <= spec_rp_um at every pose
  /// [um]: on the measured cycles when given, else on the prediction's 95th percentiles.
  double spec_ap_um = 0.0, spec_rp_um = 0.0;
  /// The measured cycles' instrument (a coordinate's standard uncertainty [um]) and the decision
  /// rule of their verdict, as iso9283's: guard (ISO 14253-1: conformance proven, non-conformance
  /// proven, or neither) or simple.
  double instrument_uncertainty_um = 0.0;
  std::string decision = "guard";
  /// (axis x, y or z, a file): ISO 230-2 deviations measured along the lines through the test
  /// cube's centre (iso230-2 --evaluate's CSV), beside the prediction.
  NamedTexts iso230_2;
  /// (figure E, M, R, A or B, its limit [um]): the ISO 230-2 verdict on the measured lines, or on
  /// the prediction's 95th percentiles where a line was not measured.
  NamedNumbers spec_230;
  /// An ISO 230-4 circular test measured about the test cube's centre in its xy mid-plane
  /// (iso230-4 --evaluate's CSV, direction,angle,deviation [um]) of radius `ballbar_radius` [mm]
  /// (0: half the cube's side, the predicted circle's), beside the prediction in a polar plot.
  std::string iso230_4;
  double ballbar_radius = 0.0;
  /// Also a one-page summary for a buyer (HTML): the summary's verdicts, the machine and its
  /// cube, and what produced them (the config's SHA-256), without the sections' detail.
  std::string summary_page;
  /// The history database (a SQLite file or a postgresql:// URI) and the machine whose trend to
  /// report (docs/history.md); the next calibration's date against --tolerance / 2 on
  /// sqrt(lambda_max) when --tolerance is given.
  std::string history, machine;
  std::string invocation = "(in process)";  ///< how it was asked for (the provenance prints it)
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
// report(const Config&, const ReportOptions&): report/report.hpp (a front over this layer).

/// `design`: the best machines for a workspace and an accuracy (the machine comes from the spec).
struct DesignOptions {
  std::string spec;
  std::string out;
  int threads = 0;
  bool resume = false;
  std::optional<unsigned> seed;
  bool certify = false;
  double certify_tolerance = 1e-3;
  /// The summary's table shows this many front designs, spread evenly along the front (its two
  /// ends included); 0: all. The files always hold the whole front.
  int top = 10;
  /// A parameter of the spec (its path) that colours front.svg's points (viridis); empty: none.
  std::string color_by;
  /// Also report.html in the folder: the front, the chosen design against the base design, the
  /// costs and the assumptions left out.
  bool report = false;
  /// The front design the report compares with the base design (its id); -1: the front's knee
  /// (nearest the ideal point, each objective scaled to the front's range).
  long choose = -1;
  bool json = false;
  /// Stops the analysis when set (Interrupted, "cancelled"); nullptr: the process's interrupt
  /// flag, which SIGINT and SIGTERM set (the command line's). Another thread may set it.
  const std::atomic<bool>* cancel = nullptr;
};
Result design(const DesignOptions& o);

/// `history`: the machine's calibrations and acceptance tests kept in a database over time
/// (docs/history.md). One analysis, its subcommand the `action`.
enum class HistoryAction { add, list, show, remove, export_records, trend };
struct HistoryOptions {
  HistoryAction action = HistoryAction::list;
  std::string file;     ///< add: a calibrated config, or validate's, iso9283's, iso230-2's or iso230-4's --json
  std::string machine;  ///< add, export, trend: the machine's ID; list: only its records
  std::string date;     ///< add: YYYY-MM-DD[THH:MM] (UTC) the measurement was made; empty: now
  /// The database: a SQLite file or a postgresql:// URI; empty: $TRICEPT_HISTORY, else
  /// tricept-history.sqlite in the current folder.
  std::string db;
  long long record = 0;       ///< show, remove: the record's number
  std::string format = "csv";  ///< export: csv or json
  bool removed = false;       ///< list, export: the removed records too
  double alpha = 0.01;        ///< trend: the significance level of the change tests
  /// trend: a bound on sqrt(lambda_max(U_y)) over the cube [um]: the predicted date the machine
  /// leaves it (`next_calibration`); 0: none.
  double spec_um = 0.0;
  /// trend: an ISO 9283 AP_P specification [um]: the date the evaluated tests' largest AP_P
  /// (of the poses) reaches it, by weighted least squares over them (`next_acceptance`); 0: none.
  double spec_ap_um = 0.0;
  bool json = false;
};
Result history(const HistoryOptions& o);

}  // namespace tricept::app
