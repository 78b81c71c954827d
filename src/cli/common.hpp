#pragma once
/// \file
/// What every subcommand of tricept-unc shares: options, exit codes, errors, number parsing and
/// output helpers.

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "config.hpp"
#include "tricept/kinematics/status.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/sweep/functions.hpp"

namespace tricept::cli {

/// Exit codes of tricept-unc (README, "Exit codes").
enum ExitCode : int {
  kExitOk = 0,           ///< success
  kExitInternal = 1,     ///< an unexpected internal error, or stdout could not be written
  kExitUsage = 2,        ///< bad command line or config
  kExitKinematics = 3,   ///< point unreachable, out of stroke, singular, or no forward solution
};

/// A bad command line: exit 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The machine cannot do what was asked: exit 3.
struct KinematicsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Options that every subcommand takes.
struct CommonOptions {
  std::string config_path;  ///< empty: the built-in paper machine
  bool json = false;
};

/// The action chosen on the command line, run after parsing.
using Action = std::function<int()>;

/// Adds --config and --json to a subcommand.
void add_common_options(CLI::App& sub, CommonOptions& options);

/// The config named by --config, or the built-in paper machine. Throws ConfigError.
Config load_config(const CommonOptions& options);

/// The config's workspace.cube; throws ConfigError naming `command` when the config has none.
const Cube& require_cube(const Config& config, const std::string& command);

/// Parses N positional numbers strictly (whole string, finite). Throws UsageError naming the
/// command, the argument and why.
template <std::size_t N>
std::array<double, N> parse_numbers(const std::vector<std::string>& args, const std::array<const char*, N>& names,
                                    const std::string& command);

/// Writes the whole text to stdout and flushes; throws std::runtime_error when that fails.
void write_stdout(const std::string& text);

/// printf into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

/// JSON of a matrix as nested arrays, row-major; of a vector as a flat array.
nlohmann::ordered_json to_json(const Eigen::MatrixXd& m);
nlohmann::ordered_json to_json_vector(const Eigen::VectorXd& v);
nlohmann::ordered_json pose_json(const Pose<double>& pose);

/// A readable matrix block with row and column labels.
std::string matrix_table(const Eigen::MatrixXd& m, const std::vector<std::string>& rows,
                         const std::vector<std::string>& cols, const char* cell_format);

/// Throws KinematicsError naming the point and the status, unless `status` is ok (or
/// out_of_stroke when `allow_out_of_stroke`).
void require_status(Status status, const std::string& what, bool allow_out_of_stroke = false);

/// "A0 = 214.709106 mm, A1 = ..." for the rods whose flag is false.
std::string out_of_stroke_rods(const Eigen::Vector3d& rods, const std::array<bool, 3>& in_stroke);

/// Throws std::runtime_error when any value is not finite (a guard: the library reports
/// failures as statuses, so this means a bug, never a silent NaN on the output).
void require_finite(const Eigen::MatrixXd& m, const char* what);

/// A progress bar on stderr, drawn only when stderr is a terminal (never in pipes, files or CI).
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();
  /// A callback for SweepOptions::progress, or an empty function when stderr is no terminal.
  std::function<void(long, long)> callback();
  /// Clears the bar's line.
  void finish();

 private:
  std::string label_;
  bool active_ = false, drawn_ = false;
  int last_percent_ = -1;
};

/// The command line: parses argv and, when `run_actions`, runs the chosen subcommand. Returns the
/// exit code (README, "Exit codes"); never throws.
int run_cli(int argc, const char* const* argv, bool run_actions = true);

/// Registers each subcommand (one file each).
void setup_ik(CLI::App& app, Action& action);
void setup_fk(CLI::App& app, Action& action);
void setup_point(CLI::App& app, Action& action);
void setup_sweep(CLI::App& app, Action& action);
void setup_maps(CLI::App& app, Action& action);
void setup_cube(CLI::App& app, Action& action);
void setup_mc(CLI::App& app, Action& action);
void setup_budget(CLI::App& app, Action& action);
void setup_certify(CLI::App& app, Action& action);

/// The points of a cube that `mc --cube` uses: its 8 corners, 6 face centres and centre, named.
std::vector<std::pair<std::string, Eigen::Vector3d>> cube_points(const Cube& cube);

/// The sensitivity of a config's model at a pose of the inverse kinematics: A = dQ/dx (3 x n,
/// full model's autodiff route) and U_y = A U_x A^T. Throws KinematicsError (with `where`) for a
/// singular or near-singular pose.
struct ModelSensitivity {
  double condition = 0.0;
  Eigen::Matrix<double, 3, Eigen::Dynamic> A;
  Eigen::Matrix3d U_y = Eigen::Matrix3d::Zero();
};
ModelSensitivity model_sensitivity(const Config& config, const PoseTrig<double>& trig, double z,
                                   const Eigen::Vector3d& rods, const std::string& where);

/// What the sweep and the maps extremise for a config: the paper's closed form for its five
/// inputs on the paper's joint angles (all 15 base matrices), else the full model's autodiff
/// route with the base matrices of U_x's nonzeros when `base_matrices`.
SweepModel sweep_model(const Config& config, bool base_matrices);

/// The names of a config's inputs, in the order of U_x.
std::vector<std::string> input_names(const Config& config);

/// The unit of input j's sensitivity coefficient: "mm/mm", "mm/1" or "mm/K".
std::string sensitivity_unit(const Config& config, int j);

}  // namespace tricept::cli
