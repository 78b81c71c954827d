#pragma once
/// \file
/// Measurement planning: which N of M candidate poses to measure so that the calibration
/// identifies the deviations best. A greedy D-optimal pass, then exchanges (DETMAX: add the best
/// candidate, drop the worst pose, until the pose dropped is the one just added), maximising one
/// of the classical criteria of the scaled information matrix M = sum_k J_k^T J_k (columns of J
/// scaled by the deviations' prior standard uncertainties, rows by the measurement's sigma).
/// Machine or instrument frame. Declarations only; the definitions are in `plan.txx`.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tricept/model/geometry.hpp"
#include "tricept/support/compiled.hpp"

namespace tricept {

/// What the plan maximises.
enum class PlanCriterion {
  D,   ///< log det M / L (D-optimality)
  A,   ///< - trace M^-1 (A-optimality; reported as trace M^-1)
  E,   ///< lambda_min(M) (E-optimality)
  O1,  ///< (s_1 ... s_L)^(1/L) / sqrt(m), s_i the singular values of the stacked J (Borm and Menq)
  O2,  ///< s_min / s_max (inverse condition number)
  O3,  ///< s_min (minimum singular value)
  O4,  ///< s_min^2 / s_max (noise amplification index, Nahvi and Hollerbach)
  G,   ///< - max over the cube's grid of sqrt(lambda_max(U_y)) after calibration (reported as that max [mm])
};

/// "D", "A", ..., "G".
inline const char* to_string(PlanCriterion c) noexcept {
  static const char* const names[] = {"D", "A", "E", "O1", "O2", "O3", "O4", "G"};
  return names[static_cast<int>(c)];
}

/// Settings of `plan_measurements`.
struct PlanOptions {
  int poses = 0;                      ///< N
  PlanCriterion criterion = PlanCriterion::D;
  std::vector<int> parameters;        ///< deviations the calibration will identify
  std::vector<double> scales;         ///< their prior standard uncertainties (one each)
  double sigma_mm = 0.01;             ///< standard uncertainty of a measured coordinate
  /// The instrument frame: the registration's 6 parameters (rotation about the candidates'
  /// centroid, translation) join the information matrix as nuisance parameters, and every
  /// criterion is of the deviations' block after they are eliminated (the Schur complement
  /// M_tt - M_tr M_rr^-1 M_rt: what the measurements tell of the deviations when the instrument's
  /// pose is identified with them).
  bool instrument = false;
  std::vector<Eigen::Vector3d> grid;  ///< G: points of the cube where U_y is predicted
  int max_exchanges = 500;
  int random_plans = 20;              ///< random plans of the same size to compare with
  std::uint64_t seed = 1;
};

/// Result of `plan_measurements`.
struct PlanResult {
  bool ok = false;
  std::string message;
  std::vector<int> chosen;             ///< indices into the candidates, ascending
  double criterion = 0.0;              ///< as the enum describes it (A and G: the value to minimise)
  std::vector<double> random_criteria; ///< the same criterion for `random_plans` random plans
  int exchanges = 0;
  double seconds = 0.0;
};

/// Chooses `options.poses` of the candidate commanded lengths [mm] of the machine `nominal`.
TRICEPT_INLINE PlanResult plan_measurements(const Geometry<double>& nominal,
                                            const std::vector<Eigen::Vector3d>& candidates, const PlanOptions& options);

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/calibration/plan.txx"
#endif
