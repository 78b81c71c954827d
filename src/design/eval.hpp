#pragma once
/// \file
/// One evaluated design of `tricept-unc design`, its line in the checkpoint `designs.csv`, and
/// the evaluator that runs batches of designs (reusing the checkpoint's, on threads, or on MPI
/// ranks) and appends each finished design to the checkpoint as it finishes.

#include <cstdio>
#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "design/spec.hpp"
#include "tricept/analysis/design_metrics.hpp"

namespace tricept::app {

/// A design and what it achieves. Lengths [mm].
struct DesignRecord {
  long id = -1;                 ///< its place in the run's order (the same for any thread or rank count)
  std::string origin;           ///< "base", "screening" or "generation-K"
  std::vector<double> x;        ///< the parameter values, in the spec's order
  /// "ok"; "out_of_stroke" (the required cube leaves the stroke, or the largest cube is below
  /// min_side: accuracy not judged); "unreachable", "singular", "ill_conditioned" (a pose of the
  /// judged cube); "invalid_config" (the values make no valid config).
  std::string status = "invalid_config";
  /// Sum of the constraints' relative violations; 0: feasible (docs/design.md, "Constraints").
  double violation = 0.0;
  DesignMetrics metrics;
  double cost = 0.0;            ///< tolerance cost
  double geometry_cost = 0.0;   ///< the spec's costs of the parameter values (`geometry_cost`; not in the checkpoint)
  /// The smallest translational stiffness at the tool point over the judged cube [N/um] and
  /// where, when the spec needs it (min_stiffness; 0 otherwise, and for a design not judged).
  double min_stiffness = 0.0;
  Eigen::Vector3d min_stiffness_at = Eigen::Vector3d::Zero();
  bool feasible() const noexcept { return violation == 0.0; }
};

/// The constraints an infeasible design violates, by the spec's names joined by '+'
/// ("max_sqrt_lambda_max", "min_side", "max_u_z", "min_stiffness", "min_stroke_margin", "cube_in_stroke",
/// "joint_limits"), "pose" for a point without a usable pose, "invalid_config"; "" when feasible.
std::string violated_constraints(const DesignSpec& spec, const DesignRecord& r);

/// Judges the design at x (never throws for a bad design: its status says why).
DesignRecord evaluate_design(const DesignSpec& spec, long id, const std::vector<double>& x);

/// The value of objective o for a record, in its natural sense and unit.
double objective_value(const DesignRecord& r, Objective o);

/// The objectives to minimise (larger-is-better negated); an infeasible design gets 1e9 plus its
/// violation in every objective, so feasible designs dominate it and less violation dominates more.
std::vector<double> fitness(const DesignSpec& spec, const DesignRecord& r);

/// The checkpoint's first line (format and the spec's SHA-256) and its column names.
std::string checkpoint_magic(const DesignSpec& spec);
std::string csv_header(const DesignSpec& spec, bool timings);
/// A record as a CSV line (no newline); numbers in their shortest exact form.
std::string csv_row(const DesignSpec& spec, const DesignRecord& r, bool timings);

/// A record as doubles and back (the MPI messages); the status as its index.
std::vector<double> record_to_doubles(const DesignRecord& r);
DesignRecord record_from_doubles(const double* v, std::size_t parameters);
std::size_t record_doubles(std::size_t parameters);

/// Evaluates batches of designs, numbered in request order. With `resume`, designs of the
/// checkpoint are reused (their values must equal this run's); the others run on `threads`
/// threads, or through `remote` when set (MPI), and are appended to the checkpoint one line at
/// a time as they finish.
class DesignEvaluator {
 public:
  /// Runs `todo` (id and x); calls `done` with each finished record (from one thread at a time).
  using Remote = std::function<void(const std::vector<std::pair<long, std::vector<double>>>& todo,
                                    const std::function<void(DesignRecord&&)>& done)>;
  /// Opens (or with `resume` reads and continues) the checkpoint at `path`. Throws UsageError
  /// for a checkpoint that exists without `resume`, or with it one of another spec or corrupt.
  DesignEvaluator(const DesignSpec& spec, std::string path, bool resume, int threads, Remote remote = {});
  ~DesignEvaluator();
  DesignEvaluator(const DesignEvaluator&) = delete;
  DesignEvaluator& operator=(const DesignEvaluator&) = delete;

  /// The records of designs xs, in order; throws Interrupted on SIGINT/SIGTERM or `cancel`
  /// (finished designs are in the checkpoint).
  std::vector<DesignRecord> evaluate(const std::vector<std::vector<double>>& xs, const std::string& origin);
  /// Every record of this run so far, by id.
  const std::map<long, DesignRecord>& records() const { return records_; }
  long reused() const { return reused_; }
  long computed() const { return computed_; }
  /// Seconds spent computing designs this run (wall time of evaluate's new work).
  double compute_seconds() const { return compute_seconds_; }
  /// Calls fn(done, total) after each finished design of a batch.
  std::function<void(long, long)> progress;
  /// The flag `evaluate` polls (io/interrupt.hpp cancel_flag): nullptr, the process's interrupt
  /// flag; else the analysis' own token (DesignOptions::cancel).
  const std::atomic<bool>* cancel = nullptr;

 private:
  void append(const DesignRecord& r);
  const DesignSpec& spec_;
  std::string path_;
  int fd_ = -1;
  int threads_ = 0;
  Remote remote_;
  std::map<long, DesignRecord> checkpoint_, records_;
  long next_id_ = 0, reused_ = 0, computed_ = 0;
  double compute_seconds_ = 0.0;
  std::mutex mutex_;
};

}  // namespace tricept::app
