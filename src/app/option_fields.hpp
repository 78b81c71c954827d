#pragma once
/// \file
/// Each analysis' options declared once, field by field, in the manner of Drake's `Serialize`
/// lists: a field's name (its C++ member's, which is also Python's attribute and keyword), the
/// member, the command line's flag, the help, and its traits (bounds, choices, a pair's parts,
/// whether the default is shown, required, what it excludes). From these lists come:
/// - the command line's options (src/cli/cli.cpp `bind_fields`: a flag, a value checked against
///   the bounds or the choices, a typed value read from its text by app/option_text.hpp);
/// - the Python module's attributes of each options class (src/python/module.cpp);
/// - the option tables of docs/options.md (`tricept-unc-options-doc`; ctest `docs_options`
///   fails when the file is not what the lists make).
/// Adding an option is its member in app/analyses.hpp and its line here. The analyses check
/// their options themselves (`check_bounds` with the same `bounds::`), for callers that skip
/// the fronts.

#include <array>
#include <tuple>
#include <type_traits>

#include "app/analyses.hpp"

namespace tricept::app {

/// What a field's declaration says besides its name, member, flag and help.
struct FieldTraits {
  const Bounds* bounds = nullptr;                     ///< a number's closed range
  const std::vector<std::string>* choices = nullptr;  ///< the words a text may be
  std::array<const char*, 2> parts{};                 ///< a pair's two numbers ("A", "B")
  const char* unit = nullptr;                         ///< a pair's unit ("um, um/m")
  bool show_default = false;                          ///< the command line's help shows the default
  bool required = false;                              ///< the command line requires it
  const char* excludes = nullptr;                     ///< another field's name the command line refuses beside it
  const char* example = nullptr;                      ///< a KEY=VALUE list's example, for its message ("z=750")
};

/// One option: `member` of `O`, of type `T`.
template <class O, class T>
struct Field {
  using Options = O;
  using Type = T;
  const char* name;  ///< the member's name: Python's attribute and keyword
  T O::*member;
  const char* flag;  ///< the command line's: "--grid", "--out,-o", or a positional argument's name ("input")
  const char* help;
  FieldTraits traits;
};

template <class O, class T>
constexpr Field<O, T> field(const char* name, T O::*member, const char* flag, const char* help, FieldTraits traits = {}) {
  return {name, member, flag, help, traits};
}

/// --temperature, one declaration for every analysis that takes it (app/temperature.hpp).
template <class O>
constexpr auto temperature_field() {
  return field("temperature", &O::temperature, "--temperature",
               "the measured temperature [degC]: T for every thermal input, or NAME=T,... (the config's thermal inputs at it, their sensor_uncertainty in place of their tolerance)");
}

/// --tool-table (path, compensate): declared once.
template <class O>
constexpr auto tool_table_field() {
  return field("tool_table", &O::tool_table, "--tool-table",
               "LinuxCNC's tool table [mm] for G43 Hn / G49: the tool in force lengthens the tool vector along its axis (Z = -L; docs/controller.md)");
}

/// An acceptance test's --loads (iso9283, iso230-2, iso230-4): declared once.
template <class O>
constexpr auto acceptance_loads_field() {
  return field("loads", &O::loads, "--loads",
               "the predicted test under the config's loads: gravity (its masses: nothing cuts in the test), all (the tool's force and moment too) or none",
               {.choices = &members::iso_loads, .show_default = true});
}

/// The tracker's options (--tracker X,Y,Z --tracker-range A,B --tracker-transverse C,D --tracker-k K).
inline auto fields_of(const TrackerOptions*) {
  using O = TrackerOptions;
  return std::make_tuple(
      field("station", &O::station, "--tracker", "X,Y,Z: a laser tracker's station [mm] in the measuring frame"),
      field("range", &O::range, "--tracker-range", "A,B: the tracker's MPE along the beam A + B * distance [um, um/m]",
            {.parts = {"A", "B"}, .unit = "um, um/m"}),
      field("transverse", &O::transverse, "--tracker-transverse", "C,D: the tracker's MPE across the beam C + D * distance [um, um/m]",
            {.parts = {"C", "D"}, .unit = "um, um/m"}),
      field("k", &O::k, "--tracker-k", "coverage factor of the tracker's MPEs", {.bounds = &bounds::tracker_k, .show_default = true}));
}

/// The measurements' options that calibrate and validate share: the file or the two joined, the
/// points' unit, the temperatures' reference, the instrument's or the tracker's model.
template <class O>
auto measurement_fields() {
  return std::make_tuple(
      field("measurements", &O::measurements, "measurements",
            "CSV: A0,A1,A-1 (commanded, mm), x,y,z (measured), sxx..szz, sx,sy,sz or sigma, id, T (degC); - for stdin"),
      field("poses", &O::poses, "--poses", "instead of MEAS.csv: the controller's log of commanded lengths (id,A0,A1,A-1), with --points"),
      field("points", &O::points, "--points",
            "the instrument's measured points (id or Point, X,Y,Z in any case, uncertainty columns, T), joined on id"),
      field("points_unit", &O::points_unit, "--points-unit",
            "the unit of the measured points, their uncertainties and the tracker station: mm, m, in or um",
            {.choices = &members::points_units, .show_default = true}),
      field("reference_temperature", &O::reference_temperature, "--reference-temperature",
            "[degC] the temperature of the config's machine: a line's column T less this drives its thermal input",
            {.bounds = &bounds::temperature, .show_default = true}),
      field("instrument", &O::instrument, "--instrument", "A,B: standard uncertainty A + B * distance [um, um/m] where the CSV gives none",
            {.parts = {"A", "B"}, .unit = "um, um/m"}),
      field("tracker", &O::tracker, "--tracker", "where the CSV gives no uncertainty"));
}

// Each analysis' options, in the order of its command line's help.

inline auto fields_of(const IkOptions*) {  // its point: the positional X Y Z
  using O = IkOptions;
  return std::make_tuple(temperature_field<O>());
}

inline auto fields_of(const FkOptions*) {  // its rods: the positional A0 A1 A-1
  using O = FkOptions;
  return std::make_tuple(temperature_field<O>());
}

inline auto fields_of(const PointOptions*) {
  using O = PointOptions;
  return std::make_tuple(field("coverage_factor", &O::coverage_factor, "--coverage-factor,-k",
            "coverage factor k of the expanded uncertainty", {.bounds = &bounds::coverage_factor, .show_default = true}),
      field("coverage_probability", &O::coverage_probability, "--coverage-probability,-p",
            "coverage probability p of the expanded uncertainty: k = k_p of the normal distribution", {.bounds = &bounds::probability, .excludes = "coverage_factor"}),
      field("ellipsoid_probability", &O::ellipsoid_probability, "--ellipsoid-probability",
            "coverage probability of the ellipsoid", {.bounds = &bounds::probability, .show_default = true}),
      temperature_field<O>());
}

inline auto fields_of(const SweepAnalysisOptions*) {
  using O = SweepAnalysisOptions;
  return std::make_tuple(field("method", &O::method, "--method",
            "direct, base (the paper's), both, or auto (both for the paper's five inputs, else direct)", {.choices = &members::sweep_methods, .show_default = true}),
      field("grid", &O::grid, "--grid",
            "rays per side of the (alpha, beta) grid", {.bounds = &bounds::rays, .show_default = true}),
      field("coverage_factor", &O::coverage_factor, "--coverage-factor,-k",
            "coverage factor k of the expanded uncertainty U = k sqrt(lambda_max)", {.bounds = &bounds::coverage_factor, .show_default = true}),
      field("spec_um", &O::spec_um, "--spec-um",
            "the specified U = k sqrt(lambda_max) [um]: PASS or FAIL (exit 3) on the cube's worst point", {.bounds = &bounds::iso_spec}),
      field("samples", &O::samples, "--samples",
            "samples per ray that bracket the stationary points", {.bounds = &bounds::ray_samples, .show_default = true}),
      field("threads", &O::threads, "--threads",
            "worker threads (0: all cores); results are identical for any count", {.bounds = &bounds::threads, .show_default = true}),
      temperature_field<O>());
}

inline auto fields_of(const MapsOptions*) {
  using O = MapsOptions;
  return std::make_tuple(field("out", &O::out, "--out,-o",
            "output folder (created if needed); files appear complete or not at all", {.required = true}),
      field("grid", &O::grid, "--grid",
            "rays per side of the (alpha, beta) grid (memory: about 3 KB a ray)", {.bounds = &bounds::rays, .show_default = true}),
      field("samples", &O::samples, "--samples",
            "samples per ray that bracket the stationary points", {.bounds = &bounds::ray_samples, .show_default = true}),
      field("face_grid", &O::face_grid, "--face-grid",
            "points per side of each face for the largest uncertainty", {.bounds = &bounds::face_grid, .show_default = true}),
      field("slice", &O::slice, "--slice",
            "AXIS=VALUE[,...]: also the largest uncertainty on interior slices of the cube (z=750: the plane z = 750 mm; --face-grid points per side)", {.example = "z=750"}),
      field("threads", &O::threads, "--threads",
            "worker threads (0: all cores)", {.bounds = &bounds::threads, .show_default = true}),
      field("no_plots", &O::no_plots, "--no-plots",
            "write the CSV files only (no gnuplot needed)"));
}

inline auto fields_of(const CubeOptions*) {
  using O = CubeOptions;
  return std::make_tuple(field("check", &O::check, "--check",
            "instead, check the config's workspace.cube: rod lengths over it and the worst margin (exit 3 if outside)"),
      field("certify", &O::certify, "--certify",
            "also prove an upper bound on the largest cube's side: no larger axis-aligned cube lies inside the workspace", {.excludes = "check"}),
      field("certify_tolerance", &O::certify_tolerance, "--certify-tol",
            "with --certify: the bound at most this above the side attained [mm]", {.bounds = &bounds::cube_certify_tolerance, .show_default = true}),
      field("threads", &O::threads, "--threads",
            "with --certify: worker threads (0: all cores); results are identical for any count", {.bounds = &bounds::threads, .show_default = true}));
}

inline auto fields_of(const McOptions*) {
  using O = McOptions;
  return std::make_tuple(field("cube", &O::cube, "--cube",
            "the cube's 8 corners, 6 face centres and centre instead of one point"),
      field("trials", &O::trials, "--trials",
            "fixed number of trials (default: adaptive, JCGM 101 7.9)", {.bounds = &bounds::mc_trials}),
      field("seed", &O::seed, "--seed",
            "random seed; the same seed gives the same output for any --threads", {.show_default = true}),
      field("probability", &O::probability, "--probability,-p",
            "coverage probability", {.bounds = &bounds::probability, .show_default = true}),
      field("digits", &O::digits, "--digits",
            "significant digits of u for the numerical tolerance", {.bounds = &bounds::mc_digits, .show_default = true}),
      field("threads", &O::threads, "--threads",
            "worker threads (0: all cores)", {.bounds = &bounds::threads, .show_default = true}),
      temperature_field<O>());
}

inline auto fields_of(const BudgetOptions*) {
  using O = BudgetOptions;
  return std::make_tuple(field("cube", &O::cube, "--cube",
            "the range of each input's share over the cube and where it dominates"),
      field("grid", &O::grid, "--grid",
            "points per side of the grid over the cube", {.bounds = &bounds::budget_grid, .show_default = true}),
      field("tighten", &O::tighten, "--tighten",
            "NAME=VALUE[,...]: what if these inputs had these tolerances (rods=0.004,base_radius=0.005; an input's name; mm): the budget and the worst case before and after, the config unchanged", {.example = "rods=0.004; several separated by commas"}),
      temperature_field<O>());
}

inline auto fields_of(const StiffnessOptions*) {
  using O = StiffnessOptions;
  return std::make_tuple(field("cube", &O::cube, "--cube",
            "over the config's cube: the smallest translational stiffness and the largest deflection under the loads, each a converged extremum, and where"),
      field("grid", &O::grid, "--grid",
            "with --cube: points per side of the grid the polish starts from", {.bounds = &bounds::stiffness_grid, .show_default = true}),
      field("threads", &O::threads, "--threads",
            "worker threads (0: all cores); results are identical for any count", {.bounds = &bounds::threads, .show_default = true}));
}

inline auto fields_of(const CertifyAnalysisOptions*) {
  using O = CertifyAnalysisOptions;
  return std::make_tuple(field("tolerance", &O::tolerance, "--tol",
            "stop when each gap is at most this fraction of the element's range", {.bounds = &bounds::certify_tolerance, .show_default = true}),
      field("coverage_factor", &O::coverage_factor, "--coverage-factor,-k",
            "coverage factor k of U = k sqrt(lambda_max), printed beside the bound", {.bounds = &bounds::coverage_factor, .show_default = true}),
      field("spec_um", &O::spec_um, "--spec-um",
            "the specified U = k sqrt(lambda_max) [um]: PASS when proved within it, FAIL when exceeded (exit 3), UNDECIDED (exit 3)", {.bounds = &bounds::iso_spec}),
      field("threads", &O::threads, "--threads",
            "worker threads (0: all cores); results are identical for any count", {.bounds = &bounds::threads, .show_default = true}));
}

inline auto fields_of(const CalibrateOptions*) {
  using O = CalibrateOptions;
  return std::tuple_cat(measurement_fields<O>(),
    std::make_tuple(field("params", &O::params, "--params",
            "auto (the identifiable subset) or deviations, comma separated (base.A.x,...,rod.C.scale)", {.show_default = true}),
      field("prior", &O::prior, "--prior",
            "add the config's inputs as Gaussian priors (maximum a posteriori)"),
      field("loss", &O::loss, "--loss",
            "none, huber:K or cauchy:K (K in units of the normalised residual)", {.show_default = true}),
      field("frame", &O::frame, "--frame",
            "machine (points in the fixed frame) or instrument (registration identified)", {.choices = &members::frames, .show_default = true}),
      field("rank_tolerance", &O::rank_tolerance, "--rank-tol",
            "relative singular value below which a direction is not identifiable", {.bounds = &bounds::rank_tolerance, .show_default = true}),
      field("min_singular_value", &O::min_singular_value, "--min-sv",
            "auto: keep the combinations the measurements know to better than 1/S of their prior (scaled singular value > S)", {.bounds = &bounds::min_singular_value, .show_default = true}),
      field("holdout", &O::holdout, "--holdout",
            "hold out this share of the measurements (evenly spread), fit the rest and check the calibration on them (as validate)", {.bounds = &bounds::holdout}),
      field("out", &O::out, "--out,-o",
            "write the calibrated machine as a config (atomically; not for a rank-deficient fit, nor one that fails its checks: exit 3)"),
      field("force", &O::force, "--force",
            "write --out even when the fit fails its checks (chi-square, a deviation beyond 5 prior u, temperatures out of range); its header says so")));
}

inline auto fields_of(const ValidateOptions*) {
  using O = ValidateOptions;
  return std::tuple_cat(std::make_tuple(field("calibration", &O::calibration, "calibration",
            "the calibrated config (written by calibrate --out)", {.required = true})),
    measurement_fields<O>(),
    std::make_tuple(field("frame", &O::frame, "--frame",
            "machine (points in the fixed frame) or instrument (with --registration)", {.choices = &members::frames, .show_default = true}),
      field("registration", &O::registration, "--registration",
            "with --frame instrument: wx,wy,wz,tx,ty,tz [rad, mm], the instrument's pose y = R(w) Q + t (e.g. from calibrate --frame instrument --json)")));
}

inline auto fields_of(const SimulateOptions*) {
  using O = SimulateOptions;
  return std::make_tuple(field("truth", &O::truth, "--truth",
            "config of the true machine (e.g. a calibrated config)", {.required = true}),
      field("poses", &O::poses, "--poses",
            "random poses in the nominal config's cube", {.bounds = &bounds::simulate_poses}),
      field("plan", &O::plan, "--plan",
            "CSV with columns A0,A1,A-1 (e.g. from tricept-unc plan)"),
      field("noise", &O::noise, "--noise",
            "standard uncertainty of each measured coordinate [mm]", {.bounds = &bounds::noise, .show_default = true}),
      field("outliers", &O::outliers, "--outliers",
            "fraction of measurements with a gross error of 50 noise", {.bounds = &bounds::outliers, .show_default = true}),
      field("seed", &O::seed, "--seed",
            "random seed", {.show_default = true}),
      field("frame", &O::frame, "--frame",
            "machine or instrument", {.choices = &members::frames, .show_default = true}),
      field("registration", &O::registration, "--registration",
            "wx,wy,wz,tx,ty,tz: the instrument's pose [rad, mm]: y = R(w) Q + t"),
      field("tracker", &O::tracker, "--tracker", "noise drawn from it instead of --noise; the CSV gets sxx..szz"),
      field("temperature_range", &O::temperature_range, "--temperature-range",
            "T1,T2 [degC]: each pose at a temperature uniform in it, the truth's thermal input applied; the CSV gets T", {.parts = {"T1", "T2"}, .unit = "degC"}),
      field("reference_temperature", &O::reference_temperature, "--reference-temperature",
            "[degC] the temperature of the truth's geometry", {.bounds = &bounds::temperature, .show_default = true}),
      field("iso9283", &O::iso9283, "--iso9283",
            "ISO 9283 cycles (pose,cycle,x,y,z) at the test poses instead of calibration poses (docs/acceptance.md)"),
      field("iso_cycles", &O::iso_cycles, "--cycles",
            "with --iso9283 or --iso230-2: cycles (0: the standard's, ISO 9283's 30, ISO 230-2's 5)", {.bounds = &bounds::simulate_iso_cycles, .show_default = true}),
      field("iso_cube", &O::iso_cube, "--cube",
            "with --iso9283, --iso230-2 or --iso230-4: the test cube, largest or config (as iso9283's)", {.choices = &members::iso_cubes, .show_default = true}),
      field("iso_plane", &O::iso_plane, "--plane",
            "with --iso9283: the measuring plane, 1-6 (as iso9283's)", {.bounds = &bounds::iso_plane, .show_default = true}),
      field("iso230_2", &O::iso230_2, "--iso230-2",
            "an ISO 230-2 test (target,cycle,direction,deviation [mm]) instead: the truth along the line, --noise the interferometer's along it (docs/acceptance.md)"),
      field("axis", &O::axis, "--axis",
            "with --iso230-2: the line's direction, x, y or z", {.choices = &members::iso230_axes, .show_default = true}),
      field("through", &O::through, "--through",
            "with --iso230-2: X,Y,Z [mm], a point of the line (default: the test cube's centre)"),
      field("length", &O::length, "--length",
            "with --iso230-2: the travel [mm] (default: the test cube's side)", {.bounds = &bounds::iso230_length}),
      field("targets", &O::targets, "--targets",
            "with --iso230-2: targets over the travel", {.bounds = &bounds::iso230_targets, .show_default = true}),
      field("iso230_4", &O::iso230_4, "--iso230-4",
            "an ISO 230-4 circular test (direction,angle,deviation [um]) instead: the truth around the circle both ways, --noise the ballbar's (docs/acceptance.md)"),
      field("ballbar_centre", &O::ballbar_centre, "--centre",
            "with --iso230-4: X,Y,Z [mm], the ballbar's pivot (default: the test cube's centre)"),
      field("ballbar_radius", &O::ballbar_radius, "--radius",
            "with --iso230-4: R [mm], the ballbar's length (default: half the test cube's side)", {.bounds = &bounds::iso230_4_radius}),
      field("circle_plane", &O::circle_plane, "--circle-plane",
            "with --iso230-4: the circle's plane, xy, yz or zx (iso230-4's --plane)", {.choices = &members::circle_planes, .show_default = true}),
      field("ballbar_points", &O::ballbar_points, "--points",
            "with --iso230-4: readings a revolution each way", {.bounds = &bounds::iso230_4_points, .show_default = true}),
      field("feed", &O::feed, "--feed",
            "with --iso230-4: the feed [mm/min], with --servo-gain (as iso230-4's)", {.bounds = &bounds::feed}),
      field("servo_gain", &O::servo_gain, "--servo-gain",
            "with --iso230-4: K1,K2,K3 [1/s], the rods' position-loop gains, with --feed"),
      field("out", &O::out, "--out,-o",
            "output CSV (default: stdout)"));
}

inline auto fields_of(const PathOptions*) {
  using O = PathOptions;
  return std::make_tuple(field("input", &O::input, "input",
            "the path: a CSV with a header naming x, y, z [mm], or G-code; - for stdin", {.required = true}),
      field("format", &O::format, "--format",
            "csv, gcode, or auto (by the extension: .csv; .nc .gcode .ngc .tap .cnc)", {.choices = &members::path_formats, .show_default = true}),
      field("tolerance_um", &O::tolerance_um, "--tolerance",
            "flag points whose expanded U = k sqrt(lambda_max) exceeds it [um]", {.bounds = &bounds::path_tolerance}),
      field("densify", &O::densify, "--densify",
            "sample every segment at most this far apart [mm]", {.bounds = &bounds::densify}),
      field("chord", &O::chord, "--chord",
            "arcs (G2, G3) as chords within this distance of the arc [mm]", {.bounds = &bounds::chord, .show_default = true}),
      field("work_offset", &O::work_offset, "--work-offset",
            "X,Y,Z: the program's origin (G54) in the machine's fixed frame [mm], added to every point; G-code with G54 needs it"),
      tool_table_field<O>(),
      field("coverage_factor", &O::coverage_factor, "--k",
            "coverage factor k of U", {.bounds = &bounds::path_k, .show_default = true}),
      field("skip_rapids", &O::skip_rapids, "--skip-rapids",
            "G-code: do not judge rapid moves (G0); a rapid's end point is judged when a feed move starts there"),
      field("by_line", &O::by_line, "--by-line",
            "one row a program line (its points' worst U, counts) instead of one a point"),
      field("threads", &O::threads, "--threads",
            "worker threads (0: all cores)", {.bounds = &bounds::threads}),
      field("out", &O::out, "--out,-o",
            "output CSV, written atomically (default: stdout)"),
      temperature_field<O>());
}

inline auto fields_of(const PlanAnalysisOptions*) {
  using O = PlanAnalysisOptions;
  return std::make_tuple(field("poses", &O::poses, "--poses",
            "poses to choose", {.bounds = &bounds::plan_poses, .required = true}),
      field("candidates", &O::candidates, "--candidates",
            "random candidate poses in the cube", {.bounds = &bounds::plan_candidates, .show_default = true}),
      field("criterion", &O::criterion, "--criterion",
            "D, A, E, O1, O2, O3, O4 or G", {.choices = &members::plan_criteria, .show_default = true}),
      field("sigma", &O::sigma, "--sigma",
            "standard uncertainty of a measured coordinate [mm]", {.bounds = &bounds::noise, .show_default = true}),
      field("seed", &O::seed, "--seed",
            "random seed of the candidates and the random plans", {.show_default = true}),
      field("random_plans", &O::random_plans, "--random-plans",
            "random plans of the same size to compare with", {.bounds = &bounds::random_plans, .show_default = true}),
      field("frame", &O::frame, "--frame",
            "machine, or instrument (the registration's 6 parameters identified with the deviations)", {.choices = &members::frames, .show_default = true}),
      field("out", &O::out, "--out,-o",
            "write the chosen poses as CSV (id,x,y,z,A0,A1,A-1), atomically"));
}

inline auto fields_of(const ReportOptions*) {
  using O = ReportOptions;
  return std::make_tuple(field("out", &O::out, "--out,-o",
            "the HTML file, written atomically", {.required = true}),
      field("calibration", &O::calibration, "--calibration",
            "a calibration result (tricept-unc calibrate --json) to report on"),
      field("certify", &O::certify, "--certify",
            "add the certified bounds of U_y over the cube (interval branch and bound)"),
      field("certify_tolerance", &O::certify_tolerance, "--certify-tol",
            "with --certify: each gap at most this fraction of its range", {.bounds = &bounds::certify_tolerance, .show_default = true}),
      field("tolerance_um", &O::tolerance_um, "--tolerance",
            "the summary judges U = 2 sqrt(lambda_max) over the cube against it [um]", {.bounds = &bounds::path_tolerance}),
      field("mc_trials", &O::mc_trials, "--mc-trials",
            "Monte Carlo trials a point (the cube's 15 points)", {.bounds = &bounds::report_mc_trials, .show_default = true}),
      field("pdf", &O::pdf, "--pdf",
            "also print the page to this PDF with headless Chromium (A4)"),
      field("iso9283", &O::iso9283, "--iso9283",
            "measured ISO 9283 cycles (pose,cycle,x,y,z [mm]): the acceptance section puts their figures beside the prediction"),
      field("spec_ap_um", &O::spec_ap_um, "--spec-ap",
            "the accepted AP_P [um]: the summary's verdict, on the measured cycles or the prediction's p95", {.bounds = &bounds::iso_spec}),
      field("spec_rp_um", &O::spec_rp_um, "--spec-rp",
            "the accepted RP [um]: the summary's verdict, on the measured cycles or the prediction's p95", {.bounds = &bounds::iso_spec}),
      field("instrument_uncertainty_um", &O::instrument_uncertainty_um, "--instrument-uncertainty",
            "with --iso9283: the instrument's standard uncertainty of a measured coordinate [um]: the verdict's guard bands (ISO 14253-1) and the prediction of what is measured",
            {.bounds = &bounds::instrument_um}),
      field("decision", &O::decision, "--decision",
            "with --iso9283 and a --spec-*: guard (ISO 14253-1:2017: conformance proven, non-conformance proven, or neither) or simple (the figures against the specs alone)",
            {.choices = &members::iso_decisions, .show_default = true}),
      field("iso230_2", &O::iso230_2, "--iso230-2",
            "AXIS=FILE[,...]: ISO 230-2 deviations measured along the lines through the test cube's centre (iso230-2 --evaluate's CSV)", {.example = "x=DEV.csv"}),
      field("spec_230", &O::spec_230, "--spec-230",
            "FIGURE=UM[,...] (E, M, R, A, B): the ISO 230-2 verdict, on the measured lines or the prediction's p95", {.example = "A=10,R=5"}),
      field("iso230_4", &O::iso230_4, "--iso230-4",
            "an ISO 230-4 circular test measured about the test cube's centre in its xy mid-plane (iso230-4 --evaluate's CSV, deviations in um): beside the prediction in a polar plot"),
      field("ballbar_radius", &O::ballbar_radius, "--ballbar-radius",
            "the measured circular test's R [mm] (default: half the test cube's side, the predicted circle's)", {.bounds = &bounds::iso230_4_radius}),
      field("summary_page", &O::summary_page, "--summary-page",
            "also a one-page summary for a buyer (HTML): the verdicts, the machine, the cube, the config's SHA-256"),
      field("history", &O::history, "--history",
            "a history database (SQLite file or postgresql://...): the machine's trend (its changes, drift and, with --tolerance, the next calibration's date)"),
      field("machine", &O::machine, "--machine", "with --history: the machine's ID"));
}

inline auto fields_of(const DesignOptions*) {
  using O = DesignOptions;
  return std::make_tuple(field("spec", &O::spec, "spec",
            "the design spec (YAML: base config, parameters, constraints, objectives, search)", {.required = true}),
      field("out", &O::out, "--out,-o",
            "output folder: designs.csv (the checkpoint), front.csv, front.json, front.svg, front-ID.yaml", {.required = true}),
      field("threads", &O::threads, "--threads",
            "worker threads (0: all cores); results are identical for any count", {.bounds = &bounds::threads, .show_default = true}),
      field("resume", &O::resume, "--resume",
            "continue the run whose checkpoint is in --out (finished designs are not recomputed)"),
      field("seed", &O::seed, "--seed",
            "overrides the spec's search.seed"),
      field("report", &O::report, "--report",
            "also report.html in the folder: the front, the chosen design against the base design, the costs, the assumptions left out"),
      field("choose", &O::choose, "--choose",
            "with --report: the front design (its id) compared with the base design (default: the front's knee)"),
      field("certify", &O::certify, "--certify",
            "re-check each front design's sqrt(lambda_max) by certified bounds (interval branch and bound)"),
      field("certify_tolerance", &O::certify_tolerance, "--certify-tol",
            "with --certify: each gap at most this fraction of its range", {.bounds = &bounds::certify_tolerance, .show_default = true}),
      field("top", &O::top, "--top",
            "the summary shows this many front designs, spread evenly along the front (0: all)", {.bounds = &bounds::design_top, .show_default = true}),
      field("color_by", &O::color_by, "--color-by",
            "a parameter of the spec (its path) that colours front.svg's points"));
}

inline auto fields_of(const CompensateOptions*) {
  using O = CompensateOptions;
  return std::make_tuple(field("program", &O::program, "program",
            "the program: G-code, or a CSV with a header naming x, y, z [mm] (not with --table)"),
      field("calibration", &O::calibration, "--calibration",
            "the calibrated config (written by calibrate --out)", {.required = true}),
      field("controller", &O::controller, "--controller",
            "the config of the kinematics the controller runs (default: the nominal config the calibration records)"),
      field("out", &O::out, "--out,-o",
            "the compensated program, written atomically"),
      field("table", &O::table, "--table",
            "instead of a program: a volumetric compensation table over the calibration's cube (CSV)"),
      field("step", &O::step, "--step",
            "--table: the grid spacing [mm]", {.bounds = &bounds::table_step}),
      field("max_error_um", &O::max_error_um, "--max-error",
            "--table: choose the spacing so that trilinear interpolation errs at most this [um]", {.bounds = &bounds::table_error}),
      field("temperatures", &O::temperatures, "--temperatures",
            "--table: temperatures [degC], increasing: one table each, interpolated linearly in T between them (its error printed)", {.unit = "degC"}),
      field("threads", &O::threads, "--threads",
            "worker threads for --table (0: all cores)", {.bounds = &bounds::threads}),
      field("format", &O::format, "--format",
            "csv, gcode, or auto (by the extension)", {.choices = &members::path_formats, .show_default = true}),
      field("chord", &O::chord, "--chord",
            "arcs (G2, G3) as straight moves within this distance of the arc [mm]", {.bounds = &bounds::chord, .show_default = true}),
      field("densify", &O::densify, "--densify",
            "G-code: split every move into pieces at most this long [mm]", {.bounds = &bounds::densify}),
      field("work_offset", &O::work_offset, "--work-offset",
            "X,Y,Z: the program's origin (G54) in the machine's fixed frame [mm]"),
      tool_table_field<O>(),
      field("deflection", &O::deflection, "--deflection",
            "also correct the sag: the tool point's deflection under the controller config's loads (its stiffness and loads sections, docs/stiffness.md)"),
      field("temperature", &O::temperature, "--temperature",
            "the measured temperature [degC]: T for every thermal input of the calibration, or NAME=T,... (the calibrated machine at it, its expansion corrected)"),
      field("coverage_factor", &O::coverage_factor, "--coverage-factor,-k",
            "k of the remaining expanded uncertainty", {.bounds = &bounds::coverage_factor, .show_default = true}));
}

inline auto fields_of(const Iso9283Options*) {
  using O = Iso9283Options;
  return std::make_tuple(field("cube", &O::cube, "--cube",
            "the test cube: largest (ISO 9283 6.2) or config (its workspace.cube)", {.choices = &members::iso_cubes, .show_default = true}),
      field("plane", &O::plane, "--plane",
            "the measuring plane: 1-6, the cube's diagonal planes (docs/acceptance.md)", {.bounds = &bounds::iso_plane, .show_default = true}),
      field("cycles", &O::cycles, "--cycles",
            "cycles of the predicted test (ISO 9283: 30)", {.bounds = &bounds::iso_cycles, .show_default = true}),
      field("machines", &O::machines, "--machines",
            "machines of the prediction (Monte Carlo)", {.bounds = &bounds::iso_machines, .show_default = true}),
      field("seed", &O::seed, "--seed",
            "random seed", {.show_default = true}),
      field("threads", &O::threads, "--threads",
            "worker threads (0: all cores); results are identical for any count", {.bounds = &bounds::threads}),
      field("evaluate", &O::evaluate, "--evaluate",
            "a CSV of measured cycles (pose,cycle,x,y,z; optionally the commanded cx,cy,cz, then the test's poses): its figures beside the prediction"),
      field("unit", &O::unit, "--unit",
            "with --evaluate: the measured cycles' unit, mm, m, in or um", {.choices = &members::points_units, .show_default = true}),
      field("frame", &O::frame, "--frame",
            "with --evaluate: the measured points' frame, machine or instrument", {.choices = &members::frames, .show_default = true}),
      field("registration", &O::registration, "--registration",
            "with --frame instrument: wx,wy,wz,tx,ty,tz [rad, mm], the instrument's pose y = R(w) Q + t (e.g. from calibrate --frame instrument)"),
      field("bootstrap", &O::bootstrap, "--bootstrap",
            "resamples of the cycles for the measured figures' 95 % intervals", {.bounds = &bounds::iso_bootstrap, .show_default = true}),
      field("spec_ap_um", &O::spec_ap_um, "--spec-ap",
            "with --evaluate: the accepted AP_P [um] (exit 3 when a pose exceeds it)", {.bounds = &bounds::iso_spec}),
      field("spec_rp_um", &O::spec_rp_um, "--spec-rp",
            "with --evaluate: the accepted RP [um] (exit 3 when a pose exceeds it)", {.bounds = &bounds::iso_spec}),
      field("instrument_uncertainty_um", &O::instrument_uncertainty_um, "--instrument-uncertainty",
            "the instrument's standard uncertainty of a measured coordinate [um]: with --evaluate each figure's U (k = 2) by Monte Carlo over it, predicting added to every point",
            {.bounds = &bounds::instrument_um}),
      field("tracker", &O::tracker, "--tracker", "or the instrument as a laser tracker's model: each point's covariance at its pose (in place of --instrument-uncertainty)"),
      field("decision", &O::decision, "--decision",
            "with --spec-ap/--spec-rp: guard (ISO 14253-1:2017: conformance proven at most spec - U, non-conformance beyond spec + U, else neither, exit 4) or simple (the figure against the spec alone)",
            {.choices = &members::iso_decisions, .show_default = true}),
      acceptance_loads_field<O>(),
      temperature_field<O>());
}

inline auto fields_of(const Iso230Options*) {
  using O = Iso230Options;
  return std::make_tuple(field("axis", &O::axis, "--axis",
            "the line's direction: x, y or z", {.choices = &members::iso230_axes, .show_default = true}),
      field("through", &O::through, "--through",
            "X,Y,Z [mm]: a point of the line (default: the test cube's centre)"),
      field("cube", &O::cube, "--cube",
            "the test cube for the default point and travel: largest or config", {.choices = &members::iso_cubes, .show_default = true}),
      field("length", &O::length, "--length",
            "the measured travel [mm], centred on the point (default: the test cube's side)", {.bounds = &bounds::iso230_length}),
      field("targets", &O::targets, "--targets",
            "targets, evenly spaced over the travel", {.bounds = &bounds::iso230_targets, .show_default = true}),
      field("cycles", &O::cycles, "--cycles",
            "approaches of each target in each direction (ISO 230-2: 5)", {.bounds = &bounds::iso_cycles, .show_default = true}),
      field("machines", &O::machines, "--machines",
            "machines of the prediction (Monte Carlo)", {.bounds = &bounds::iso_machines, .show_default = true}),
      field("seed", &O::seed, "--seed",
            "random seed", {.show_default = true}),
      field("threads", &O::threads, "--threads",
            "worker threads (0: all cores); results are identical for any count", {.bounds = &bounds::threads}),
      field("evaluate", &O::evaluate, "--evaluate",
            "a CSV of measured deviations (target,cycle,direction,deviation [mm]): its figures"),
      field("spec_a_um", &O::spec_a_um, "--spec-a", "with --evaluate: the accepted A [um]", {.bounds = &bounds::iso_spec}),
      field("spec_e_um", &O::spec_e_um, "--spec-e", "with --evaluate: the accepted E [um]", {.bounds = &bounds::iso_spec}),
      field("spec_m_um", &O::spec_m_um, "--spec-m", "with --evaluate: the accepted M [um]", {.bounds = &bounds::iso_spec}),
      field("spec_r_um", &O::spec_r_um, "--spec-r", "with --evaluate: the accepted R [um]", {.bounds = &bounds::iso_spec}),
      field("spec_b_um", &O::spec_b_um, "--spec-b", "with --evaluate: the accepted B [um]", {.bounds = &bounds::iso_spec}),
      field("instrument_uncertainty_um", &O::instrument_uncertainty_um, "--instrument-uncertainty",
            "the instrument's standard uncertainty of a deviation [um]: with --evaluate each figure's U (k = 2) by Monte Carlo over it, predicting added to every approach",
            {.bounds = &bounds::instrument_um}),
      field("decision", &O::decision, "--decision",
            "with a --spec-*: guard (ISO 14253-1:2017: conformance proven at most spec - U, non-conformance beyond spec + U, else neither, exit 4) or simple (the figure against the spec alone)",
            {.choices = &members::iso_decisions, .show_default = true}),
      acceptance_loads_field<O>(),
      temperature_field<O>());
}

inline auto fields_of(const Iso230_4Options*) {
  using O = Iso230_4Options;
  return std::make_tuple(field("centre", &O::centre, "--centre",
            "X,Y,Z [mm]: the ballbar's pivot, the circle's centre (default: the test cube's centre)"),
      field("radius", &O::radius, "--radius",
            "R [mm], the ballbar's length (default when predicting: half the test cube's side; needed with --evaluate)", {.bounds = &bounds::iso230_4_radius}),
      field("plane", &O::plane, "--plane",
            "the circle's plane: xy, yz or zx (counter-clockwise seen from the normal z, x or y)", {.choices = &members::circle_planes, .show_default = true}),
      field("cube", &O::cube, "--cube",
            "the test cube for the default centre and radius: largest or config", {.choices = &members::iso_cubes, .show_default = true}),
      field("points", &O::points, "--points",
            "points a revolution in each direction", {.bounds = &bounds::iso230_4_points, .show_default = true}),
      field("feed", &O::feed, "--feed",
            "the test's feed [mm/min], with --servo-gain: the rods follow their commands through their position loops (0: quasi-static)", {.bounds = &bounds::feed}),
      field("servo_gain", &O::servo_gain, "--servo-gain",
            "K1,K2,K3 [1/s]: the rods' position-loop gains (first order), with --feed"),
      field("machines", &O::machines, "--machines",
            "machines of the prediction (Monte Carlo)", {.bounds = &bounds::iso_machines, .show_default = true}),
      field("seed", &O::seed, "--seed",
            "random seed", {.show_default = true}),
      field("threads", &O::threads, "--threads",
            "worker threads (0: all cores); results are identical for any count", {.bounds = &bounds::threads}),
      field("evaluate", &O::evaluate, "--evaluate",
            "a CSV of a measured test (direction,angle,deviation: cw or ccw, degrees, the reading minus R): its figures"),
      field("unit", &O::unit, "--unit",
            "with --evaluate: the deviations' unit, um (default), mm, m or in", {.choices = &members::points_units, .show_default = true}),
      field("spec_g_um", &O::spec_g_um, "--spec-g", "with --evaluate: the accepted circular deviation G of each direction [um]", {.bounds = &bounds::iso_spec}),
      field("spec_gb_um", &O::spec_gb_um, "--spec-gb", "with --evaluate: the accepted bidirectional circular deviation G(b) [um]", {.bounds = &bounds::iso_spec}),
      field("instrument_uncertainty_um", &O::instrument_uncertainty_um, "--instrument-uncertainty",
            "the ballbar's standard uncertainty of a reading [um]: with --evaluate each figure's U (k = 2) by Monte Carlo, predicting added to every reading",
            {.bounds = &bounds::instrument_um}),
      field("decision", &O::decision, "--decision",
            "with a --spec-*: guard (ISO 14253-1:2017: conformance proven at most spec - U, non-conformance beyond spec + U, else neither, exit 4) or simple (the figure against the spec alone)",
            {.choices = &members::iso_decisions, .show_default = true}),
      acceptance_loads_field<O>(),
      temperature_field<O>());
}

inline auto fields_of(const HistoryOptions*) {
  using O = HistoryOptions;
  return std::make_tuple(field("file", &O::file, "file",
            "a calibrated config (calibrate --out), or the --json of validate, iso9283 --evaluate, iso230-2 --evaluate or iso230-4 --evaluate", {.required = true}),
      field("record", &O::record, "record", "the record's number (history list)", {.bounds = &bounds::history_record, .required = true}),
      field("machine", &O::machine, "--machine", "the machine's ID (add: required)"),
      field("date", &O::date, "--date", "when it was measured, YYYY-MM-DD[THH:MM] (UTC; default: now)"),
      field("db", &O::db, "--db",
            "the database: a SQLite file, or postgresql://... (default: $TRICEPT_HISTORY, else tricept-history.sqlite here)"),
      field("format", &O::format, "--format", "csv or json", {.choices = &members::history_formats, .show_default = true}),
      field("removed", &O::removed, "--removed", "the removed records too"),
      field("alpha", &O::alpha, "--alpha", "the significance level of the change tests", {.bounds = &bounds::history_alpha, .show_default = true}),
      field("spec_um", &O::spec_um, "--spec-um",
            "a bound on sqrt(lambda_max(U_y)) over the cube [um]: the predicted date the machine leaves it, with its 95 % interval",
            {.bounds = &bounds::history_spec}),
      field("spec_ap_um", &O::spec_ap_um, "--spec-ap-um",
            "an ISO 9283 AP_P specification [um]: the date the evaluated tests' largest AP_P reaches it (weighted least squares over them), with its 95 % interval",
            {.bounds = &bounds::history_spec}));
}

/// The fields of `O` (a std::tuple of Field<O, ...>).
template <class O>
auto option_fields() {
  return fields_of(static_cast<const O*>(nullptr));
}

/// Calls `f(field)` for each of `O`'s fields, in order.
template <class O, class F>
void for_each_field(F&& f) {
  std::apply([&](const auto&... field) { (f(field), ...); }, option_fields<O>());
}

}  // namespace tricept::app
