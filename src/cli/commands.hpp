#pragma once
/// \file
/// The commands of tricept-unc, one file each (src/cli/cmd_NAME.cpp): each command's options as
/// a struct and its entry point. The command line itself (CLI11, bound to these structs) is in
/// cli.cpp alone, so that a command's file compiles without CLI11.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace tricept::cli {

/// Options that every subcommand takes.
struct CommonOptions {
  std::string config_path;  ///< empty: the built-in paper machine
  bool json = false;
};

/// `tricept-unc budget` (cmd_budget.cpp): its options, and the command run on them.
struct BudgetOptions {
  CommonOptions common;
  std::vector<std::string> coordinates;
  bool cube = false;
  int grid = 11;
};
int run_budget(const BudgetOptions& o);

/// A laser tracker's model on the command line (`--tracker X,Y,Z --tracker-range A,B
/// --tracker-transverse C,D --tracker-k K`), for calibrate and simulate (measurements.hpp).
struct TrackerOptions {
  std::string station;     ///< "X,Y,Z" [mm] in the measuring frame; empty: no tracker
  std::string range;       ///< "A,B": MPE of the range A + B d [um, um/m]
  std::string transverse;  ///< "C,D": MPE across the beam C + D d [um, um/m]
  double k = 2.0;          ///< the MPEs' coverage factor
};

/// `tricept-unc calibrate` (cmd_calibrate.cpp): its options, and the command run on them.
struct CalibrateOptions {
  CommonOptions common;
  std::string measurements;
  std::string params = "auto";
  bool prior = false;
  std::string loss = "none";
  std::string out;
  std::string frame = "machine";
  std::string instrument;  ///< "A,B": a + b * distance [um, um/m]
  TrackerOptions tracker;
  std::string poses, points;       ///< separate files joined on their ids (instead of `measurements`)
  std::string points_unit = "mm";  ///< the points' unit: mm, m or in
  double reference_temperature = 20.0;  ///< [degC]: a line's T less this is its dT
  double rank_tolerance = 1e-6;
  double min_singular_value = 1.0;
};
int run_calibrate(const CalibrateOptions& o);

/// `tricept-unc certify` (cmd_certify.cpp): its options, and the command run on them.
struct CertifyCliOptions {
  CommonOptions common;
  double tolerance = 1e-3;
  int threads = 0;
};
int run_certify(const CertifyCliOptions& o);

/// `tricept-unc cube` (cmd_cube.cpp): its options, and the command run on them.
struct CubeOptions {
  CommonOptions common;
  bool check = false;
  bool certify = false;             ///< also a certified upper bound on the largest cube's side
  double certify_tolerance = 0.01;  ///< [mm]: the bound at most this above the side attained
  int threads = 0;
};
int run_cube(const CubeOptions& o);

/// `tricept-unc design` (cmd_design.cpp): its options, and the command run on them.
struct DesignOptions {
  CommonOptions common;  ///< --json only (the machine comes from the spec)
  std::string spec;
  std::string out;
  int threads = 0;
  bool resume = false;
  std::optional<unsigned> seed;
  bool certify = false;
  double certify_tolerance = 1e-3;
};
int run_design(const DesignOptions& o);

/// `tricept-unc fk` (cmd_fk.cpp): its options, and the command run on them.
struct FkOptions {
  CommonOptions common;
  std::vector<std::string> rods;
};
int run_fk(const FkOptions& o);

/// `tricept-unc ik` (cmd_ik.cpp): its options, and the command run on them.
struct IkOptions {
  CommonOptions common;
  std::vector<std::string> coordinates;
};
int run_ik(const IkOptions& o);

/// `tricept-unc maps` (cmd_maps.cpp): its options, and the command run on them.
struct MapsOptions {
  CommonOptions common;
  std::string out;
  int grid = 40;
  int samples = 16;
  int face_grid = 41;
  int threads = 0;
  bool no_plots = false;
};
int run_maps(const MapsOptions& o);

/// `tricept-unc mc` (cmd_mc.cpp): its options, and the command run on them.
struct McOptions {
  CommonOptions common;
  std::vector<std::string> coordinates;
  bool cube = false;
  long trials = 0;
  std::uint64_t seed = 1;
  double probability = 0.95;
  int digits = 2;
  int threads = 0;
};
int run_mc(const McOptions& o);

/// `tricept-unc plan` (cmd_plan.cpp): its options, and the command run on them.
struct PlanCliOptions {
  CommonOptions common;
  int poses = 0;
  int candidates = 2000;
  std::string criterion = "D";
  double sigma = 0.01;
  std::uint64_t seed = 1;
  int random_plans = 20;
  std::string frame = "machine";  ///< machine, or instrument (the registration in the information matrix)
  std::string out;
};
int run_plan(const PlanCliOptions& o);

/// `tricept-unc point` (cmd_point.cpp): its options, and the command run on them.
struct PointOptions {
  CommonOptions common;
  std::vector<std::string> coordinates;
  double coverage_factor = 2.0;
  double coverage_probability = 0.0;  ///< 0: use coverage_factor; else k = k_p of the normal
  double ellipsoid_probability = 0.95;
};
int run_point(const PointOptions& o);

/// `tricept-unc path` (cmd_path.cpp): its options, and the command run on them.
struct PathOptions {
  CommonOptions common;
  std::string input;            ///< a file, or "-" for stdin
  std::string format = "auto";  ///< csv, gcode, or auto (by the file's extension)
  double tolerance_um = 0.0;    ///< > 0: flag points whose expanded U exceeds it [um]
  double densify = 0.0;         ///< > 0: points at most this far apart along each segment [mm]
  double chord = 0.01;          ///< arcs' chord tolerance [mm]
  double coverage_factor = 2.0; ///< k of U = k sqrt(lambda_max)
  std::string out;              ///< the CSV; empty or "-": stdout
  int threads = 0;
};
int run_path(const PathOptions& o);

/// `tricept-unc report` (cmd_report.cpp): its options, and the command run on them.
struct ReportOptions {
  CommonOptions common;
  std::string out;              ///< the HTML page
  std::string calibration;      ///< a `calibrate --json` document to report on
  bool certify = false;
  double certify_tolerance = 1e-3;
  long mc_trials = 100000;      ///< Monte Carlo trials a point
  std::string pdf;              ///< also print the page to this PDF (headless Chromium)
};
int run_report(const ReportOptions& o);

/// `tricept-unc simulate` (cmd_simulate.cpp): its options, and the command run on them.
struct SimulateOptions {
  CommonOptions common;
  std::string truth;
  int poses = 0;
  std::string plan;
  double noise = 0.001;
  double outliers = 0.0;
  std::uint64_t seed = 1;
  std::string frame = "machine";
  std::string registration;  ///< "wx,wy,wz,tx,ty,tz" [rad, mm]
  TrackerOptions tracker;
  std::string temperature_range;        ///< "T1,T2" [degC]: each pose's temperature uniform in it
  double reference_temperature = 20.0;  ///< [degC]
  std::string out;
};
int run_simulate(const SimulateOptions& o);

/// `tricept-unc sweep` (cmd_sweep.cpp): its options, and the command run on them.
struct SweepCliOptions {
  CommonOptions common;
  std::string method = "auto";
  int grid = 48;
  int samples = 16;
  int threads = 0;
};
int run_sweep(const SweepCliOptions& o);

/// The command line: parses argv and, when `run_actions`, runs the chosen subcommand. Returns the
/// exit code (docs/cli.md, "Exit codes"); never throws.
int run_cli(int argc, const char* const* argv, bool run_actions = true);

/// The command line's parse alone (`args` without the program name): the chosen subcommand bound
/// to its options, which returns its exit code and throws the errors `run_cli` reports. Throws
/// UsageError with the command line's message for a bad command line. The Python module's
/// analyses: the same options, checks, messages and documents as the command line.
std::function<int()> parse_command_line(const std::vector<std::string>& args);

}  // namespace tricept::cli
