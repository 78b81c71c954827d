// The whole command line of tricept-unc as a function: main() and the CLI fuzzer call it.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include <CLI/CLI.hpp>

#include "cli/commands.hpp"
#include "io/config.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "app/analyses.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "io/text.hpp"
#include "tricept/support/batch_isa.hpp"
#include "tricept/version.hpp"

namespace tricept::cli {
using namespace tricept::app;  // the analyses, their errors and exit codes
namespace {

using app::Config;
using app::Result;

/// A subcommand's command line: the config it names, the analysis' options, and the positional
/// numbers as typed (converted with the analysis' words by `point_of`).
template <class Options>
struct Command {
  std::string config_path;  ///< empty: the built-in paper machine
  Options options;
  std::vector<std::string> coordinates;
  bool no_document = false;  ///< --json of simulate and report, whose output is a file: accepted, no effect
};

/// CLI::Range with the enforced bounds in the message as they are (app::range_violation, the
/// analyses' own words): CLI11 prints them with %f, so a bound of 1e-9 read "0.000000". A value
/// that is not a number passes here and fails in the option's own conversion, with its message.
CLI::Validator in_range(app::Bounds b) {
  return CLI::Validator(
      [b](std::string& text) -> std::string {
        double v = 0.0;
        if (app::read_number(text, v) != app::NumberStatus::ok) return {};  // number_rule() words it
        return app::range_violation(text, v, b);
      },
      "in [" + app::exact_number(b.lo) + ", " + app::exact_number(b.hi) + "]");
}

/// The project's one number rule (app::read_number) for a FLOAT option, and for an INT option
/// decimal digits with an optional sign: CLI11's own conversion would take hex (0x10, 0x1p3),
/// octal and binary prefixes, inf and nan, and a leading space.
CLI::Validator number_rule(bool integer) {
  return CLI::Validator(
      [integer](std::string& text) -> std::string {
        double v = 0.0;
        const app::NumberStatus st = app::read_number(text, v);
        if (st != app::NumberStatus::ok) return "'" + text + "' is " + app::number_problem(st);
        if (integer) {
          const std::size_t digits = text[0] == '+' || text[0] == '-' ? 1 : 0;
          if (digits == text.size() || text.find_first_not_of("0123456789", digits) != std::string::npos)
            return "'" + text + "' is not a whole number";
        }
        return {};
      },
      "");
}

/// Adds number_rule to every FLOAT and INT option of `app`'s subcommands.
void apply_number_rule(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands({}))
    for (CLI::Option* opt : sub->get_options()) {
      const std::string type = opt->get_type_name();
      if (type.rfind("FLOAT", 0) == 0) opt->check(number_rule(false));
      if (type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0) opt->check(number_rule(true));
    }
}

/// An option whose typed value (app/option_text.hpp) the command line reads from its text:
/// `convert` makes the member's value of the text, or throws UsageError in the option's words
/// ("COMMAND: FLAG: expected X,Y,Z [mm], got 'TEXT'"), which run_cli prints as a usage error.
template <class T, class Convert>
CLI::Option* add_typed_option(CLI::App& sub, const std::string& flags, T& member, const std::string& help, Convert convert) {
  return sub.add_option_function<std::string>(flags, [&member, convert](const std::string& text) { member = convert(text); }, help);
}

/// A point "X,Y,Z" [mm] into an optional vector.
CLI::Option* add_point_option(CLI::App& sub, const std::string& flag, std::optional<Eigen::Vector3d>& member, const std::string& help) {
  const std::string command = sub.get_name();
  return add_typed_option(sub, flag, member, help, [command, flag](const std::string& text) {
    return std::optional<Eigen::Vector3d>(app::numbers_from_text<3>(text, {"X", "Y", "Z"}, "mm", command, flag.c_str()));
  });
}

/// An instrument's registration "wx,wy,wz,tx,ty,tz" [rad, mm].
CLI::Option* add_registration_option(CLI::App& sub, std::optional<app::Registration>& member, const std::string& help) {
  const std::string command = sub.get_name();
  return add_typed_option(sub, "--registration", member, help, [command](const std::string& text) {
    return std::optional<app::Registration>(
        app::numbers_from_text<6>(text, {"wx", "wy", "wz", "tx", "ty", "tz"}, "rad, mm", command, "--registration"));
  });
}

/// A pair "A,B" of `unit` into an optional 2-vector.
CLI::Option* add_pair_option(CLI::App& sub, const std::string& flag, std::optional<Eigen::Vector2d>& member,
                             std::array<const char*, 2> names, const char* unit, const std::string& help) {
  const std::string command = sub.get_name();
  return add_typed_option(sub, flag, member, help, [command, flag, names, unit](const std::string& text) {
    return std::optional<Eigen::Vector2d>(app::numbers_from_text<2>(text, names, unit, command, flag.c_str()));
  });
}

/// --frame machine|instrument.
CLI::Option* add_frame_option(CLI::App& sub, MeasurementFrame& member, const std::string& help) {
  return add_typed_option(sub, "--frame", member, help, [](const std::string& text) { return app::frame_from_text(text, "--frame"); })
      ->check(CLI::IsMember(app::members::frames))
      ->default_str(app::name_of(member));
}

/// A length unit mm|m|in.
CLI::Option* add_unit_option(CLI::App& sub, const std::string& flag, app::LengthUnit& member, const std::string& help) {
  return add_typed_option(sub, flag, member, help, [flag](const std::string& text) { return app::length_unit_from_text(text, flag.c_str()); })
      ->check(CLI::IsMember(app::members::points_units))
      ->default_str(app::name_of(member));
}

/// The action chosen on the command line, run after parsing with the command line as typed.
using Action = std::function<int(const std::string& command_line)>;

/// Adds --config and --json to a subcommand.
template <class Options>
void add_common_options(CLI::App& sub, Command<Options>& c) {
  sub.add_option("--config,-c", c.config_path,
                 "YAML config of the machine and its inputs (default: the paper's machine, built in)");
  if constexpr (requires { c.options.json; })
    sub.add_flag("--json", c.options.json, "print one JSON object instead of a table");
  else
    sub.add_flag("--json", c.no_document, "print one JSON object instead of a table");
}

/// The config that --config names, or the built-in paper machine.
Config load(const std::string& path) { return path.empty() ? app::paper_config() : app::load_config_file(path); }

/// X Y Z (or A0 A1 A-1) as typed, strictly (app::parse_numbers' words).
Eigen::Vector3d point_of(const std::vector<std::string>& args, const std::array<const char*, 3>& names, const std::string& command) {
  const auto v = app::parse_numbers<3>(args, names, command);
  return {v[0], v[1], v[2]};
}

/// Prints an analysis' result (its document or its table on stdout, its log and warnings on
/// stderr) and returns its exit code.
int print(const Result& r) {
  if (!r.document.is_null()) app::write_document(r.document);
  if (!r.text.empty()) app::write_stdout(r.text);
  if (!r.log.empty()) std::fputs(r.log.c_str(), stderr);
  for (const std::string& w : r.warnings) std::fprintf(stderr, "tricept-unc: %s\n", w.c_str());
  return r.exit_code;
}

// Each subcommand's run: its config, its positional arguments, the analysis, the output.
int run_ik(Command<app::IkOptions>& c) {
  const Config config = load(c.config_path);
  c.options.point = point_of(c.coordinates, {"X", "Y", "Z"}, "ik");
  return print(app::ik(config, c.options));
}
int run_fk(Command<app::FkOptions>& c) {
  const Config config = load(c.config_path);
  c.options.rods = point_of(c.coordinates, {"A0", "A1", "A-1"}, "fk");
  return print(app::fk(config, c.options));
}
int run_point(Command<app::PointOptions>& c) {
  const Config config = load(c.config_path);
  c.options.point = point_of(c.coordinates, {"X", "Y", "Z"}, "point");
  return print(app::point(config, c.options));
}
int run_budget(Command<app::BudgetOptions>& c) {
  const Config config = load(c.config_path);
  if (!c.coordinates.empty() || !c.options.cube) c.options.point = point_of(c.coordinates, {"X", "Y", "Z"}, "budget");
  return print(app::budget(config, c.options));
}
int run_mc(Command<app::McOptions>& c) {
  const Config config = load(c.config_path);
  if (!c.coordinates.empty() || !c.options.cube) c.options.point = point_of(c.coordinates, {"X", "Y", "Z"}, "mc");
  return print(app::mc(config, c.options));
}
int run_sweep(Command<app::SweepAnalysisOptions>& c) { return print(app::sweep(load(c.config_path), c.options)); }
int run_maps(Command<app::MapsOptions>& c) { return print(app::maps(load(c.config_path), c.options)); }
int run_cube(Command<app::CubeOptions>& c) { return print(app::cube(load(c.config_path), c.options)); }
int run_certify(Command<app::CertifyAnalysisOptions>& c) { return print(app::certify(load(c.config_path), c.options)); }
int run_calibrate(Command<app::CalibrateOptions>& c) { return print(app::calibrate(load(c.config_path), c.options)); }
int run_simulate(Command<app::SimulateOptions>& c) { return print(app::simulate(load(c.config_path), c.options)); }
int run_plan(Command<app::PlanAnalysisOptions>& c) { return print(app::plan(load(c.config_path), c.options)); }
int run_path(Command<app::PathOptions>& c) {
  return print(app::path(load(c.config_path), c.options, [](const std::string& rows) { app::write_stdout(rows); }));
}
int run_report(Command<app::ReportOptions>& c, const std::string& command_line) {
  c.options.invocation = command_line;
  return print(app::report(load(c.config_path), c.options));
}
int run_design(Command<app::DesignOptions>& c) { return print(app::design(c.options)); }
int run_compensate(Command<app::CompensateOptions>& c) { return print(app::compensate(c.options)); }
int run_validate(Command<app::ValidateOptions>& c) { return print(app::validate(c.options)); }
int run_iso9283(Command<app::Iso9283Options>& c) { return print(app::iso9283(load(c.config_path), c.options)); }
int run_iso230_2(Command<app::Iso230Options>& c) { return print(app::iso230_2(load(c.config_path), c.options)); }

// One function per subcommand: its options bound to its struct (commands.hpp), its run function
// chosen as the action.

void setup_budget(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::BudgetOptions>>();
  app::BudgetOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "budget", "Uncertainty budget at a point (contributions and shares of each input), or over the cube");
  add_common_options(*sub, *c);
  sub->add_option("coordinates", c->coordinates, "X Y Z of the end point [mm] (or --cube)")->expected(3);
  sub->add_flag("--cube", o->cube, "the range of each input's share over the cube and where it dominates");
  sub->add_option("--grid", o->grid, "points per side of the grid over the cube")->check(in_range(app::bounds::budget_grid))->capture_default_str();
  sub->add_option("--tighten", o->tighten,
                  "NAME=VALUE[,...]: what if these inputs had these tolerances (rods=0.004,base_radius=0.005; an input's "
                  "name; mm): the budget and the worst case before and after, the config unchanged");
  sub->callback([c, &action] { action = [c](const std::string&) { return run_budget(*c); }; });
}

/// --tracker, --tracker-range, --tracker-transverse, --tracker-k (docs/calibration.md).
void add_tracker_options(CLI::App& sub, app::TrackerOptions& t, const std::string& use) {
  add_point_option(sub, "--tracker", t.station, "X,Y,Z: a laser tracker's station [mm] in the measuring frame (" + use + ")");
  add_pair_option(sub, "--tracker-range", t.range, {"A", "B"}, "um, um/m", "A,B: the tracker's MPE along the beam A + B * distance [um, um/m]");
  add_pair_option(sub, "--tracker-transverse", t.transverse, {"C", "D"}, "um, um/m",
                  "C,D: the tracker's MPE across the beam C + D * distance [um, um/m]");
  sub.add_option("--tracker-k", t.k, "coverage factor of the tracker's MPEs")->check(in_range(app::bounds::tracker_k))->capture_default_str();
}

/// The measurements' options that calibrate and validate share (one declaration for both):
/// the file or the two joined, the points' unit, the temperatures' reference, the instrument's or
/// the tracker's model.
template <class Options>
void add_measurement_options(CLI::App& sub, Options& o) {
  sub.add_option("measurements", o.measurements,
                 "CSV: A0,A1,A-1 (commanded, mm), x,y,z (measured), sxx..szz, sx,sy,sz or sigma, id, T (degC); - for stdin");
  sub.add_option("--poses", o.poses, "instead of MEAS.csv: the controller's log of commanded lengths (id,A0,A1,A-1), with --points");
  sub.add_option("--points", o.points, "the instrument's measured points (id or Point, X,Y,Z in any case, uncertainty columns, T), joined on id");
  add_unit_option(sub, "--points-unit", o.points_unit, "the unit of the measured points, their uncertainties and the tracker station: mm, m or in");
  sub.add_option("--reference-temperature", o.reference_temperature,
                 "[degC] the temperature of the config's machine: a line's column T less this drives its thermal input")
      ->check(in_range(app::bounds::temperature))
      ->capture_default_str();
  const std::string command = sub.get_name();
  add_typed_option(sub, "--instrument", o.instrument, "A,B: standard uncertainty A + B * distance [um, um/m] where the CSV gives none",
                   [command](const std::string& text) {
                     const Eigen::Vector2d v = app::numbers_from_text<2>(text, {"A", "B"}, "um, um/m", command, "--instrument");
                     return std::optional<InstrumentModel>(InstrumentModel{v[0], v[1]});
                   });
  add_tracker_options(sub, o.tracker, "where the CSV gives no uncertainty");
}

void setup_calibrate(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::CalibrateOptions>>();
  app::CalibrateOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "calibrate", "Identify the machine's deviations from tool-point measurements (CSV); their covariance becomes U_x");
  add_common_options(*sub, *c);
  add_measurement_options(*sub, *o);
  sub->add_option("--params", o->params, "auto (the identifiable subset) or deviations, comma separated (base.A.x,...,rod.C.scale)")
      ->capture_default_str();
  sub->add_flag("--prior", o->prior, "add the config's inputs as Gaussian priors (maximum a posteriori)");
  sub->add_option("--loss", o->loss, "none, huber:K or cauchy:K (K in units of the normalised residual)")->capture_default_str();
  add_frame_option(*sub, o->frame, "machine (points in the fixed frame) or instrument (registration identified)");
  sub->add_option("--rank-tol", o->rank_tolerance, "relative singular value below which a direction is not identifiable")
      ->check(in_range(app::bounds::rank_tolerance))
      ->capture_default_str();
  sub->add_option("--min-sv", o->min_singular_value,
                  "auto: keep the combinations the measurements know to better than 1/S of their prior (scaled singular value > S)")
      ->check(in_range(app::bounds::min_singular_value))
      ->capture_default_str();
  sub->add_option("--holdout", o->holdout,
                  "hold out this share of the measurements (evenly spread), fit the rest and check the calibration on them (as validate)")
      ->check(in_range(app::bounds::holdout));
  sub->add_option("--out,-o", o->out,
                  "write the calibrated machine as a config (atomically; not for a rank-deficient fit, nor one that fails its checks: exit 3)");
  sub->add_flag("--force", o->force,
                "write --out even when the fit fails its checks (chi-square, a deviation beyond 5 prior u, temperatures out of range); its header says so");
  sub->callback([c, &action] { action = [c](const std::string&) { return run_calibrate(*c); }; });
}

void setup_validate(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::ValidateOptions>>();
  app::ValidateOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "validate", "A calibration checked on measurements it was not fitted to: residuals against its stated uncertainty (docs/calibration.md)");
  sub->add_option("calibration", o->calibration, "the calibrated config (written by calibrate --out)")->required();
  add_measurement_options(*sub, *o);
  add_frame_option(*sub, o->frame, "machine (points in the fixed frame) or instrument (with --registration)");
  add_registration_option(*sub, o->registration,
                  "with --frame instrument: wx,wy,wz,tx,ty,tz [rad, mm], the instrument's pose y = R(w) Q + t (e.g. from calibrate --frame instrument --json)");
  sub->add_flag("--json", o->json, "print one JSON object instead of a summary");
  sub->callback([c, &action] { action = [c](const std::string&) { return run_validate(*c); }; });
}

void setup_simulate(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::SimulateOptions>>();
  app::SimulateOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "simulate", "Synthetic measurements (CSV) of a true machine at commanded lengths from the nominal config's cube or a plan");
  add_common_options(*sub, *c);
  sub->add_option("--truth", o->truth, "config of the true machine (e.g. a calibrated config)")->required();
  sub->add_option("--poses", o->poses, "random poses in the nominal config's cube")->check(in_range(app::bounds::simulate_poses));
  sub->add_option("--plan", o->plan, "CSV with columns A0,A1,A-1 (e.g. from tricept-unc plan)");
  sub->add_option("--noise", o->noise, "standard uncertainty of each measured coordinate [mm]")
      ->check(in_range(app::bounds::noise))
      ->capture_default_str();
  sub->add_option("--outliers", o->outliers, "fraction of measurements with a gross error of 50 noise")
      ->check(in_range(app::bounds::outliers))
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "random seed")->capture_default_str();
  add_frame_option(*sub, o->frame, "machine or instrument");
  add_registration_option(*sub, o->registration, "wx,wy,wz,tx,ty,tz: the instrument's pose [rad, mm]: y = R(w) Q + t");
  add_tracker_options(*sub, o->tracker, "noise drawn from it instead of --noise; the CSV gets sxx..szz");
  add_pair_option(*sub, "--temperature-range", o->temperature_range, {"T1", "T2"}, "degC",
                  "T1,T2 [degC]: each pose at a temperature uniform in it, the truth's thermal input applied; the CSV gets T");
  sub->add_option("--reference-temperature", o->reference_temperature, "[degC] the temperature of the truth's geometry")
      ->check(in_range(app::bounds::temperature))
      ->capture_default_str();
  sub->add_flag("--iso9283", o->iso9283, "ISO 9283 cycles (pose,cycle,x,y,z) at the test poses instead of calibration poses (docs/acceptance.md)");
  sub->add_option("--cycles", o->iso_cycles, "with --iso9283: cycles (ISO 9283: 30)")->check(in_range(app::bounds::iso_cycles))->capture_default_str();
  sub->add_option("--cube", o->iso_cube, "with --iso9283: the test cube, largest or config (as iso9283's)")
      ->check(CLI::IsMember(app::members::iso_cubes))
      ->capture_default_str();
  sub->add_option("--plane", o->iso_plane, "with --iso9283: the measuring plane, 1-6 (as iso9283's)")
      ->check(in_range(app::bounds::iso_plane))
      ->capture_default_str();
  sub->add_option("--out,-o", o->out, "output CSV (default: stdout)");
  sub->callback([c, &action] { action = [c](const std::string&) { return run_simulate(*c); }; });
}

void setup_path(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::PathOptions>>();
  app::PathOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "path", "The uncertainty at every point of a toolpath (CSV x,y,z or G-code), streamed: one CSV row a point");
  add_common_options(*sub, *c);
  sub->add_option("input", o->input, "the path: a CSV with a header naming x, y, z [mm], or G-code; - for stdin")->required();
  sub->add_option("--format", o->format, "csv, gcode, or auto (by the extension: .csv; .nc .gcode .ngc .tap .cnc)")
      ->check(CLI::IsMember(app::members::path_formats))
      ->capture_default_str();
  sub->add_option("--tolerance", o->tolerance_um, "flag points whose expanded U = k sqrt(lambda_max) exceeds it [um]")
      ->check(in_range(app::bounds::path_tolerance));
  sub->add_option("--densify", o->densify, "sample every segment at most this far apart [mm]")->check(in_range(app::bounds::densify));
  sub->add_option("--chord", o->chord, "arcs (G2, G3) as chords within this distance of the arc [mm]")
      ->check(in_range(app::bounds::chord))
      ->capture_default_str();
  add_point_option(*sub, "--work-offset", o->work_offset,
                  "X,Y,Z: the program's origin (G54) in the machine's fixed frame [mm], added to every point; G-code with G54 needs it");
  sub->add_option("--k", o->coverage_factor, "coverage factor k of U")->check(in_range(app::bounds::path_k))->capture_default_str();
  sub->add_flag("--skip-rapids", o->skip_rapids,
                "G-code: do not judge rapid moves (G0); a rapid's end point is judged when a feed move starts there");
  sub->add_flag("--by-line", o->by_line, "one row a program line (its points' worst U, counts) instead of one a point");
  sub->add_option("--threads", o->threads, "worker threads (0: all cores)")->check(in_range(app::bounds::threads));
  sub->add_option("--out,-o", o->out, "output CSV, written atomically (default: stdout)");
  sub->callback([c, &action] { action = [c](const std::string&) { return run_path(*c); }; });
}

void setup_plan(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::PlanAnalysisOptions>>();
  app::PlanAnalysisOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand("plan", "Choose the poses to measure for a calibration (greedy, then DETMAX exchanges)");
  add_common_options(*sub, *c);
  sub->add_option("--poses", o->poses, "poses to choose")->check(in_range(app::bounds::plan_poses))->required();
  sub->add_option("--candidates", o->candidates, "random candidate poses in the cube")->check(in_range(app::bounds::plan_candidates))->capture_default_str();
  sub->add_option("--criterion", o->criterion, "D, A, E, O1, O2, O3, O4 or G")
      ->check(CLI::IsMember(app::members::plan_criteria))
      ->capture_default_str();
  sub->add_option("--sigma", o->sigma, "standard uncertainty of a measured coordinate [mm]")->check(in_range(app::bounds::noise))->capture_default_str();
  sub->add_option("--seed", o->seed, "random seed of the candidates and the random plans")->capture_default_str();
  sub->add_option("--random-plans", o->random_plans, "random plans of the same size to compare with")->check(in_range(app::bounds::random_plans))->capture_default_str();
  add_frame_option(*sub, o->frame, "machine, or instrument (the registration's 6 parameters identified with the deviations)");
  sub->add_option("--out,-o", o->out, "write the chosen poses as CSV (id,x,y,z,A0,A1,A-1), atomically");
  sub->callback([c, &action] { action = [c](const std::string&) { return run_plan(*c); }; });
}

void setup_certify(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::CertifyAnalysisOptions>>();
  app::CertifyAnalysisOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "certify", "Certified bounds of every element of U_y and of sqrt(lambda_max) over the config's cube (interval branch and bound)");
  add_common_options(*sub, *c);
  sub->add_option("--tol", o->tolerance, "stop when each gap is at most this fraction of the element's range")
      ->check(in_range(app::bounds::certify_tolerance))
      ->capture_default_str();
  sub->add_option("--coverage-factor,-k", o->coverage_factor, "coverage factor k of U = k sqrt(lambda_max), printed beside the bound")
      ->check(in_range(app::bounds::coverage_factor))
      ->capture_default_str();
  sub->add_option("--spec-um", o->spec_um,
                  "the specified U = k sqrt(lambda_max) [um]: PASS when proved within it, FAIL when exceeded (exit 3), UNDECIDED (exit 3)")
      ->check(in_range(app::bounds::iso_spec));
  sub->add_option("--threads", o->threads, "worker threads (0: all cores); results are identical for any count")
      ->check(in_range(app::bounds::threads))
      ->capture_default_str();
  sub->callback([c, &action] { action = [c](const std::string&) { return run_certify(*c); }; });
}

void setup_cube(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::CubeOptions>>();
  app::CubeOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "cube", "The largest axis-aligned cube inside the stroke-limited workspace, with the rod lengths over it");
  add_common_options(*sub, *c);
  CLI::Option* check = sub->add_flag("--check", o->check,
                "instead, check the config's workspace.cube: rod lengths over it and the worst margin (exit 3 if outside)");
  sub->add_flag("--certify", o->certify,
                "also prove an upper bound on the largest cube's side: no larger axis-aligned cube lies inside the workspace")
      ->excludes(check);
  sub->add_option("--certify-tol", o->certify_tolerance, "with --certify: the bound at most this above the side attained [mm]")
      ->check(in_range(app::bounds::cube_certify_tolerance))
      ->capture_default_str();
  sub->add_option("--threads", o->threads, "with --certify: worker threads (0: all cores); results are identical for any count")
      ->check(in_range(app::bounds::threads))
      ->capture_default_str();
  sub->callback([c, &action] { action = [c](const std::string&) { return run_cube(*c); }; });
}

void setup_fk(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::FkOptions>>();
  CLI::App* sub = app.add_subcommand("fk", "Forward kinematics: rod lengths A0 A1 A-1 -> pose and end point Q");
  add_common_options(*sub, *c);
  sub->add_option("rods", c->coordinates, "A0 A1 A-1, the commanded rod lengths [mm] (joint to joint unless the config has a rod calibration)")->expected(3)->required();
  sub->callback([c, &action] { action = [c](const std::string&) { return run_fk(*c); }; });
}

void setup_ik(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::IkOptions>>();
  CLI::App* sub = app.add_subcommand("ik", "Inverse kinematics: end point Q -> pose (alpha, beta, z) and rod lengths");
  add_common_options(*sub, *c);
  sub->add_option("coordinates", c->coordinates, "X Y Z of the end point in the fixed frame [mm]")
      ->expected(3)
      ->required();
  sub->callback([c, &action] { action = [c](const std::string&) { return run_ik(*c); }; });
}

void setup_maps(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::MapsOptions>>();
  app::MapsOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "maps", "Influence maps over (alpha, beta) (the paper's Figures 3-10) as CSV and PNG, and the largest "
              "standard uncertainty on the cube's faces");
  add_common_options(*sub, *c);
  sub->add_option("--out,-o", o->out, "output folder (created if needed); files appear complete or not at all")
      ->required();
  sub->add_option("--grid", o->grid, "rays per side of the (alpha, beta) grid (memory: about 3 KB a ray)")->check(in_range(app::bounds::rays))->capture_default_str();
  sub->add_option("--samples", o->samples, "samples per ray that bracket the stationary points")
      ->check(in_range(app::bounds::ray_samples))
      ->capture_default_str();
  sub->add_option("--face-grid", o->face_grid, "points per side of each face for the largest uncertainty")
      ->check(in_range(app::bounds::face_grid))
      ->capture_default_str();
  sub->add_option("--slice", o->slice,
                  "AXIS=VALUE[,...]: also the largest uncertainty on interior slices of the cube (z=750: the plane z = 750 mm; "
                  "--face-grid points per side)");
  sub->add_option("--threads", o->threads, "worker threads (0: all cores)")->check(in_range(app::bounds::threads))->capture_default_str();
  sub->add_flag("--no-plots", o->no_plots, "write the CSV files only (no gnuplot needed)");
  sub->callback([c, &action] { action = [c](const std::string&) { return run_maps(*c); }; });
}

void setup_mc(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::McOptions>>();
  app::McOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "mc", "Monte Carlo (JCGM 101) at a point or over the cube, and the validation of the GUM result");
  add_common_options(*sub, *c);
  sub->add_option("coordinates", c->coordinates, "X Y Z of the end point [mm] (or --cube)")->expected(3);
  sub->add_flag("--cube", o->cube, "the cube's 8 corners, 6 face centres and centre instead of one point");
  sub->add_option("--trials", o->trials, "fixed number of trials (default: adaptive, JCGM 101 7.9)")
      ->check(in_range(app::bounds::mc_trials));
  sub->add_option("--seed", o->seed, "random seed; the same seed gives the same output for any --threads")
      ->capture_default_str();
  sub->add_option("--probability,-p", o->probability, "coverage probability")
      ->check(in_range(app::bounds::probability))
      ->capture_default_str();
  sub->add_option("--digits", o->digits, "significant digits of u for the numerical tolerance")
      ->check(in_range(app::bounds::mc_digits))
      ->capture_default_str();
  sub->add_option("--threads", o->threads, "worker threads (0: all cores)")->check(in_range(app::bounds::threads))->capture_default_str();
  sub->callback([c, &action] { action = [c](const std::string&) { return run_mc(*c); }; });
}

void setup_point(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::PointOptions>>();
  app::PointOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "point", "Uncertainty at an end point: sensitivity A, U_y = A U_x A^T, standard and expanded uncertainties");
  add_common_options(*sub, *c);
  sub->add_option("coordinates", c->coordinates, "X Y Z of the end point in the fixed frame [mm]")
      ->expected(3)
      ->required();
  CLI::Option* k = sub->add_option("--coverage-factor,-k", o->coverage_factor, "coverage factor k of the expanded uncertainty")
                       ->check(in_range(app::bounds::coverage_factor))
                       ->capture_default_str();
  sub->add_option("--coverage-probability,-p", o->coverage_probability,
                  "coverage probability p of the expanded uncertainty: k = k_p of the normal distribution")
      ->check(in_range(app::bounds::probability))
      ->excludes(k);
  sub->add_option("--ellipsoid-probability", o->ellipsoid_probability, "coverage probability of the ellipsoid")
      ->check(in_range(app::bounds::probability))
      ->capture_default_str();
  sub->callback([c, &action] { action = [c](const std::string&) { return run_point(*c); }; });
}

void setup_sweep(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::SweepAnalysisOptions>>();
  app::SweepAnalysisOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "sweep", "Extrema of U_y over the config's cube (rays of fixed alpha, beta; the paper's eq. 24 and the true range)");
  add_common_options(*sub, *c);
  sub->add_option("--method", o->method,
                  "direct, base (the paper's), both, or auto (both for the paper's five inputs, else direct)")
      ->check(CLI::IsMember(app::members::sweep_methods))
      ->capture_default_str();
  sub->add_option("--grid", o->grid, "rays per side of the (alpha, beta) grid")->check(in_range(app::bounds::rays))->capture_default_str();
  sub->add_option("--coverage-factor,-k", o->coverage_factor, "coverage factor k of the expanded uncertainty U = k sqrt(lambda_max)")
      ->check(in_range(app::bounds::coverage_factor))
      ->capture_default_str();
  sub->add_option("--spec-um", o->spec_um, "the specified U = k sqrt(lambda_max) [um]: PASS or FAIL (exit 3) on the cube's worst point")
      ->check(in_range(app::bounds::iso_spec));
  sub->add_option("--samples", o->samples, "samples per ray that bracket the stationary points")
      ->check(in_range(app::bounds::ray_samples))
      ->capture_default_str();
  sub->add_option("--threads", o->threads, "worker threads (0: all cores); results are identical for any count")
      ->check(in_range(app::bounds::threads))
      ->capture_default_str();
  sub->callback([c, &action] { action = [c](const std::string&) { return run_sweep(*c); }; });
}

void setup_compensate(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::CompensateOptions>>();
  app::CompensateOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "compensate", "A program (G-code or CSV of points) corrected for a calibrated machine whose controller keeps its nominal "
                    "kinematics (docs/controller.md)");
  sub->add_option("program", o->program, "the program: G-code, or a CSV with a header naming x, y, z [mm] (not with --table)");
  sub->add_option("--calibration", o->calibration, "the calibrated config (written by calibrate --out)")->required();
  sub->add_option("--controller", o->controller, "the config of the kinematics the controller runs (default: the nominal config the calibration records)");
  sub->add_option("--out,-o", o->out, "the compensated program, written atomically");
  sub->add_option("--table", o->table, "instead of a program: a volumetric compensation table over the calibration's cube (CSV)");
  sub->add_option("--step", o->step, "--table: the grid spacing [mm]")->check(in_range(app::bounds::table_step));
  sub->add_option("--max-error", o->max_error_um, "--table: choose the spacing so that trilinear interpolation errs at most this [um]")
      ->check(in_range(app::bounds::table_error));
  sub->add_option("--threads", o->threads, "worker threads for --table (0: all cores)")->check(in_range(app::bounds::threads));
  sub->add_option("--format", o->format, "csv, gcode, or auto (by the extension)")
      ->check(CLI::IsMember(app::members::path_formats))
      ->capture_default_str();
  sub->add_option("--chord", o->chord, "arcs (G2, G3) as straight moves within this distance of the arc [mm]")
      ->check(in_range(app::bounds::chord))
      ->capture_default_str();
  sub->add_option("--densify", o->densify, "G-code: split every move into pieces at most this long [mm]")->check(in_range(app::bounds::densify));
  add_point_option(*sub, "--work-offset", o->work_offset, "X,Y,Z: the program's origin (G54) in the machine's fixed frame [mm]");
  sub->add_option("--coverage-factor,-k", o->coverage_factor, "k of the remaining expanded uncertainty")
      ->check(in_range(app::bounds::coverage_factor))
      ->capture_default_str();
  sub->add_flag("--json", o->json, "print one JSON object instead of a summary");
  sub->callback([c, &action] { action = [c](const std::string&) { return run_compensate(*c); }; });
}

void setup_iso9283(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::Iso9283Options>>();
  app::Iso9283Options* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "iso9283", "ISO 9283 pose accuracy AP and repeatability RP at the test cube's five poses: predicted for machines built to the "
                 "config, or evaluated from measured cycles (docs/acceptance.md)");
  add_common_options(*sub, *c);
  sub->add_option("--cube", o->cube, "the test cube: largest (ISO 9283 6.2) or config (its workspace.cube)")
      ->check(CLI::IsMember(app::members::iso_cubes))
      ->capture_default_str();
  sub->add_option("--plane", o->plane, "the measuring plane: 1-6, the cube's diagonal planes (docs/acceptance.md)")
      ->check(in_range(app::bounds::iso_plane))
      ->capture_default_str();
  sub->add_option("--cycles", o->cycles, "cycles of the predicted test (ISO 9283: 30)")->check(in_range(app::bounds::iso_cycles))->capture_default_str();
  sub->add_option("--machines", o->machines, "machines of the prediction (Monte Carlo)")->check(in_range(app::bounds::iso_machines))->capture_default_str();
  sub->add_option("--seed", o->seed, "random seed")->capture_default_str();
  sub->add_option("--threads", o->threads, "worker threads (0: all cores); results are identical for any count")
      ->check(in_range(app::bounds::threads));
  sub->add_option("--evaluate", o->evaluate,
                  "a CSV of measured cycles (pose,cycle,x,y,z; optionally the commanded cx,cy,cz, then the test's poses): its figures beside the prediction");
  add_unit_option(*sub, "--unit", o->unit, "with --evaluate: the measured cycles' unit, mm, m or in");
  add_frame_option(*sub, o->frame, "with --evaluate: the measured points' frame, machine or instrument");
  add_registration_option(*sub, o->registration,
                  "with --frame instrument: wx,wy,wz,tx,ty,tz [rad, mm], the instrument's pose y = R(w) Q + t (e.g. from calibrate --frame instrument)");
  sub->add_option("--bootstrap", o->bootstrap, "resamples of the cycles for the measured figures' 95 % intervals")
      ->check(in_range(app::bounds::iso_bootstrap))
      ->capture_default_str();
  sub->add_option("--spec-ap", o->spec_ap_um, "with --evaluate: the accepted AP_P [um] (exit 3 when a pose exceeds it)")->check(in_range(app::bounds::iso_spec));
  sub->add_option("--spec-rp", o->spec_rp_um, "with --evaluate: the accepted RP [um] (exit 3 when a pose exceeds it)")->check(in_range(app::bounds::iso_spec));
  sub->callback([c, &action] { action = [c](const std::string&) { return run_iso9283(*c); }; });
}

void setup_iso230_2(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::Iso230Options>>();
  app::Iso230Options* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "iso230-2", "ISO 230-2 positioning accuracy and repeatability along a line (E, M, R, A, B): predicted for machines built to the "
                  "config, or evaluated from measured deviations (docs/acceptance.md)");
  add_common_options(*sub, *c);
  sub->add_option("--axis", o->axis, "the line's direction: x, y or z")->check(CLI::IsMember(app::members::iso230_axes))->capture_default_str();
  add_point_option(*sub, "--through", o->through, "X,Y,Z [mm]: a point of the line (default: the test cube's centre)");
  sub->add_option("--cube", o->cube, "the test cube for the default point and travel: largest or config")
      ->check(CLI::IsMember(app::members::iso_cubes))
      ->capture_default_str();
  sub->add_option("--length", o->length, "the measured travel [mm], centred on the point (default: the test cube's side)")
      ->check(in_range(app::bounds::iso230_length));
  sub->add_option("--targets", o->targets, "targets, evenly spaced over the travel")->check(in_range(app::bounds::iso230_targets))->capture_default_str();
  sub->add_option("--cycles", o->cycles, "approaches of each target in each direction (ISO 230-2: 5)")->check(in_range(app::bounds::iso_cycles))->capture_default_str();
  sub->add_option("--machines", o->machines, "machines of the prediction (Monte Carlo)")->check(in_range(app::bounds::iso_machines))->capture_default_str();
  sub->add_option("--seed", o->seed, "random seed")->capture_default_str();
  sub->add_option("--threads", o->threads, "worker threads (0: all cores); results are identical for any count")
      ->check(in_range(app::bounds::threads));
  sub->add_option("--evaluate", o->evaluate, "a CSV of measured deviations (target,cycle,direction,deviation [mm]): its figures");
  sub->callback([c, &action] { action = [c](const std::string&) { return run_iso230_2(*c); }; });
}

void setup_design(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::DesignOptions>>();
  app::DesignOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "design", "The best machines for a workspace and an accuracy: screening (a space-filling sample: Sobol or Latin hypercube), then NSGA-II over the spec's parameter ranges, "
                "the Pareto front with a config for each of its designs (docs/design.md)");
  sub->add_option("spec", o->spec, "the design spec (YAML: base config, parameters, constraints, objectives, search)")->required();
  sub->add_option("--out,-o", o->out, "output folder: designs.csv (the checkpoint), front.csv, front.json, front.svg, front-ID.yaml")
      ->required();
  sub->add_option("--threads", o->threads, "worker threads (0: all cores); results are identical for any count")
      ->check(in_range(app::bounds::threads))
      ->capture_default_str();
  sub->add_flag("--resume", o->resume, "continue the run whose checkpoint is in --out (finished designs are not recomputed)");
  sub->add_option("--seed", o->seed, "overrides the spec's search.seed");
  sub->add_flag("--report", o->report, "also report.html in the folder: the front, the chosen design against the base design, the costs, the assumptions left out");
  sub->add_option("--choose", o->choose, "with --report: the front design (its id) compared with the base design (default: the front's knee)");
  sub->add_flag("--certify", o->certify, "re-check each front design's sqrt(lambda_max) by certified bounds (interval branch and bound)");
  sub->add_option("--certify-tol", o->certify_tolerance, "with --certify: each gap at most this fraction of its range")
      ->check(in_range(app::bounds::certify_tolerance))
      ->capture_default_str();
  sub->add_option("--top", o->top, "the summary shows this many front designs, spread evenly along the front (0: all)")
      ->check(in_range(app::bounds::design_top))
      ->capture_default_str();
  sub->add_option("--color-by", o->color_by, "a parameter of the spec (its path) that colours front.svg's points");
  sub->add_flag("--json", o->json, "print one JSON object (front.json's, with timings) instead of a table");
  sub->callback([c, &action] { action = [c](const std::string&) { return run_design(*c); }; });
}

void setup_report(CLI::App& app, Action& action) {
  auto c = std::make_shared<Command<app::ReportOptions>>();
  app::ReportOptions* o = &c->options;
  CLI::App* sub = app.add_subcommand(
      "report", "One self-contained HTML page of the whole analysis (machine, points, workspace, sweep, maps, budget, Monte Carlo, "
                "certified bounds, calibration, provenance)");
  add_common_options(*sub, *c);
  sub->add_option("--out,-o", o->out, "the HTML file, written atomically")->required();
  sub->add_option("--calibration", o->calibration, "a calibration result (tricept-unc calibrate --json) to report on");
  sub->add_flag("--certify", o->certify, "add the certified bounds of U_y over the cube (interval branch and bound)");
  sub->add_option("--certify-tol", o->certify_tolerance, "with --certify: each gap at most this fraction of its range")
      ->check(in_range(app::bounds::certify_tolerance))
      ->capture_default_str();
  sub->add_option("--tolerance", o->tolerance_um, "the summary judges U = 2 sqrt(lambda_max) over the cube against it [um]")
      ->check(in_range(app::bounds::path_tolerance));
  sub->add_option("--mc-trials", o->mc_trials, "Monte Carlo trials a point (the cube's 15 points)")
      ->check(in_range(app::bounds::report_mc_trials))
      ->capture_default_str();
  sub->add_option("--pdf", o->pdf, "also print the page to this PDF with headless Chromium (A4)");
  sub->add_option("--iso9283", o->iso9283, "measured ISO 9283 cycles (pose,cycle,x,y,z [mm]): the acceptance section puts their figures beside the prediction");
  sub->add_option("--spec-ap", o->spec_ap_um, "the accepted AP_P [um]: the summary's verdict, on the measured cycles or the prediction's p95")
      ->check(in_range(app::bounds::iso_spec));
  sub->add_option("--spec-rp", o->spec_rp_um, "the accepted RP [um]: the summary's verdict, on the measured cycles or the prediction's p95")
      ->check(in_range(app::bounds::iso_spec));
  sub->add_option("--iso230-2", o->iso230_2,
                  "AXIS=FILE[,...]: ISO 230-2 deviations measured along the lines through the test cube's centre (iso230-2 --evaluate's CSV)");
  sub->add_option("--spec-230", o->spec_230,
                  "FIGURE=UM[,...] (E, M, R, A, B): the ISO 230-2 verdict, on the measured lines or the prediction's p95");
  sub->add_option("--summary-page", o->summary_page,
                  "also a one-page summary for a buyer (HTML): the verdicts, the machine, the cube, the config's SHA-256");
  sub->callback([c, &action] { action = [c](const std::string& command_line) { return run_report(*c, command_line); }; });
}

/// Every subcommand of tricept-unc, bound to `action` once parsed.
void setup_app(CLI::App& app, Action& action) {
  app.set_version_flag("--version", std::string("tricept-unc ") + tricept::kVersion);
  app.require_subcommand(1);
  setup_ik(app, action);
  setup_fk(app, action);
  setup_point(app, action);
  setup_sweep(app, action);
  setup_maps(app, action);
  setup_cube(app, action);
  setup_mc(app, action);
  setup_budget(app, action);
  setup_certify(app, action);
  setup_calibrate(app, action);
  setup_validate(app, action);
  setup_simulate(app, action);
  setup_path(app, action);
  setup_plan(app, action);
  setup_report(app, action);
  setup_design(app, action);
  setup_compensate(app, action);
  setup_iso9283(app, action);
  setup_iso230_2(app, action);
  apply_number_rule(app);
}

const char* const kAppDescription =
    "tricept-unc: kinematics and positioning uncertainty (GUM) of Tricept-type parallel kinematic machines";

}  // namespace

int run_cli(int argc, const char* const* argv, bool run_actions) {
  CLI::App app{kAppDescription};
  Action action;
  setup_app(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "tricept-unc: usage error: %s (see --help)\n", e.what());
    return kExitUsage;
  } catch (const UsageError& e) {  // an option's text that is not its typed value (add_typed_option)
    std::fprintf(stderr, "tricept-unc: usage error: %s\n", e.what());
    return kExitUsage;
  }
  if (!run_actions) return kExitOk;
  // The batch kernels' cap: a misspelt value would silently be no cap.
  if (const std::string isa = tricept::detail::batch_isa_environment_error(); !isa.empty()) {
    std::fprintf(stderr, "tricept-unc: usage error: %s\n", isa.c_str());
    return kExitUsage;
  }
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
  try {
    return action ? action(command_line) : kExitUsage;
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "tricept-unc: %s; no partial output was left\n", e.what());
    return 128 + e.signal;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "tricept-unc: config error: %s\n", e.what());
    return kExitUsage;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "tricept-unc: usage error: %s\n", e.what());
    return kExitUsage;
  } catch (const KinematicsError& e) {
    std::fprintf(stderr, "tricept-unc: %s\n", e.what());
    return kExitKinematics;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "tricept-unc: output error: %s\n", e.what());
    return kExitOutput;
  } catch (const BrokenPipe&) {
    return kExitBrokenPipe;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tricept-unc: error: %s\n", e.what());
    return kExitInternal;
  }
}

}  // namespace tricept::cli
