#pragma once
/// \file
/// `path` as a typed result: the uncertainty at every point of a toolpath (a CSV of points or
/// G-code), streamed: the rows go to the caller's sink (or --out) chunk by chunk as they are
/// computed, and the summary of the whole path is the result (the counts by status, the worst
/// point, the longest stretch over the tolerance, the long moves); what the command line renders
/// on stderr, or as its --json document.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/temperature.hpp"
#include "io/path_input.hpp"

namespace tricept::app {

/// Without --densify, a move longer than this is judged at its end points only, and the summary
/// says so [mm]. On the paper's machine sqrt(lambda_max) changes by up to about 0.02 um/mm over
/// the cube (4.5-6.1 um over 80 mm from the centre), so a 10 mm move can hide ~0.2 um between
/// its ends; a curved variation more.
constexpr double kLongMoveMm = 10.0;

/// The path's counts, point by point (`add`).
struct PathCounts {
  long points = 0, with_result = 0, over = 0, out_of_stroke = 0, unreachable = 0, singular = 0, ill_conditioned = 0,
       invalid = 0, joint_limit = 0, behind_base = 0;
  double worst = -1.0;  ///< the largest sqrt(lambda_max) [mm]
  long worst_line = 0;
  double worst_point[3] = {0, 0, 0};
  // The longest run of consecutive points over the tolerance.
  long run_length = 0, run_first = 0;
  double run_mm = 0.0;
  long best_length = 0, best_first = 0, best_last = 0;
  double best_mm = 0.0;
  bool have_previous = false;
  double previous[3] = {0, 0, 0};
  // Moves longer than kLongMoveMm between judged points (checked without --densify).
  long long_moves = 0, long_rapids = 0, longest_line = 0;
  double longest_mm = 0.0;
  long skipped_rapids = 0;  ///< --skip-rapids: rapid points not judged

  /// Counts point `p` with its status, sqrt(lambda_max) [mm] and whether it is over the tolerance.
  void add(const PathPoint& p, Status st, double largest, bool over_tol) {
    ++points;
    const bool has = has_pose(st);
    if (st == Status::out_of_stroke) ++out_of_stroke;
    if (st == Status::unreachable) ++unreachable;
    if (st == Status::singular) ++singular;
    if (st == Status::ill_conditioned) ++ill_conditioned;
    if (st == Status::invalid_input) ++invalid;
    if (st == Status::joint_limit) ++joint_limit;
    if (st == Status::behind_base) ++behind_base;
    double step = 0.0;
    if (have_previous && !p.resumes)
      step = std::sqrt((p.x - previous[0]) * (p.x - previous[0]) + (p.y - previous[1]) * (p.y - previous[1]) +
                       (p.z - previous[2]) * (p.z - previous[2]));
    if (p.resumes) run_length = 0;  // the stretch does not run across skipped rapids
    if (step > kLongMoveMm) {
      ++long_moves;
      long_rapids += p.rapid;
      if (step > longest_mm) {
        longest_mm = step;
        longest_line = p.line;
      }
    }
    previous[0] = p.x, previous[1] = p.y, previous[2] = p.z;
    have_previous = true;
    if (has) {
      ++with_result;
      if (largest > worst) {
        worst = largest;
        worst_line = p.line;
        worst_point[0] = p.x, worst_point[1] = p.y, worst_point[2] = p.z;
      }
    }
    if (over_tol) {
      ++over;
      if (run_length == 0) {
        run_first = p.line;
        run_mm = 0.0;
      } else {
        run_mm += step;
      }
      ++run_length;
      if (run_length > best_length) {
        best_length = run_length;
        best_first = run_first;
        best_last = p.line;
        best_mm = run_mm;
      }
    } else {
      run_length = 0;
    }
  }
};

/// The path under the config's loads (docs/stiffness.md): each point's deflection, a systematic
/// error beside U_y, and the uncertainty of U_y + U_d; the columns `over` and u_max stay U_y's.
struct PathUnderLoad {
  double largest_deflection = -1.0;  ///< the largest |d| [mm]
  long largest_deflection_line = 0;
  double largest_deflection_point[3] = {0, 0, 0};
  double worst = -1.0;               ///< the largest sqrt(lambda_max(U_y + U_d)) [mm]
  long worst_line = 0;
  double worst_point[3] = {0, 0, 0};
  long over = 0;                     ///< points whose k sqrt(lambda_max(U_y + U_d)) exceeds the tolerance
  long no_stiffness = 0;             ///< points with a result but no stiffness there (singular springs)

  void add(const PathPoint& p, double deflection, double largest, bool over_tol) {
    if (deflection > largest_deflection) {
      largest_deflection = deflection;
      largest_deflection_line = p.line;
      largest_deflection_point[0] = p.x, largest_deflection_point[1] = p.y, largest_deflection_point[2] = p.z;
    }
    if (largest > worst) {
      worst = largest;
      worst_line = p.line;
      worst_point[0] = p.x, worst_point[1] = p.y, worst_point[2] = p.z;
    }
    over += over_tol;
  }
};

struct PathSummary {
  std::string config_source;
  PathOptions options;              ///< as given (its token cleared): what the renderings name
  const char* model_name = "";      ///< the closed form or the full model's SIMD kernel
  bool joint_limits = false;        ///< the machine has joint limits (their count is shown)
  PathCounts counts;
  std::optional<PathUnderLoad> under_load;  ///< the config has loads
  std::vector<TemperatureReading> temperatures;  ///< --temperature: the machine's as measured
  /// --tool-table: the tool lengths L [mm] the program's G43 put in force, in order of first use,
  /// and each one's points.
  std::vector<std::pair<double, long>> tool_lengths;
};

/// The options checked, the input read chunk by chunk (one thread reads the next while this one
/// is computed), every point's row to `rows` (or --out, atomically), the counts; SIGINT or the
/// token stops it.
PathSummary compute(const Config& config, const PathOptions& o, const Sink& rows);
nlohmann::ordered_json to_json(const PathSummary& s);
std::string to_text(const PathSummary& s);

}  // namespace tricept::app
