#pragma once
/// \file
/// Certified bounds over the cube by interval branch and bound (after Merlet's ALIAS and Tannous,
/// Caro and Goldsztejn 2014): for each element of U_y, its minimum and maximum over the cube are
/// enclosed between a certified bound (no point of the cube goes beyond it) and a value attained
/// at a point; boxes are bisected only while they can still move the bound, until the gap is at
/// most `tolerance` times the element's range. The same for the rod lengths (the stroke premise),
/// for sqrt(lambda_max(U_y)), and a subdivision that certifies the other premises on the whole
/// cube: the inverse kinematics is defined (w^2, v^2, h^2, d^2 > 0) and det W_3x3, det F exclude
/// zero (no singular pose). For the paper's model (its five inputs, closed-form eq. 20) or a full
/// error model (its implicit function theorem, `full_sensitivity_explicit`). The interval code
/// is in `context.hpp` and `certify.txx` (header-only mode includes them; compiled mode links
/// them).

#include <array>
#include <atomic>
#include <functional>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "tricept/kinematics/status.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept {

/// Settings of the certification.
struct CertifyOptions {
  /// Stop a bound when bound - attained <= tolerance * range, the range being the element's
  /// attained max - min over the cube (for the rods and lambda_max: of the rod or quantity).
  double tolerance = 1e-3;
  int threads = 0;                  ///< 0: all cores; the result is identical for any count
  long max_boxes = 20'000'000;      ///< boxes in all; beyond it the bounds are reported not converged
  int premise_depth = 30;           ///< the premise subdivision stops below side / 2^depth
  bool smart_split = true;          ///< bisect the axis that contributes most to the overestimate
  const std::atomic<bool>* cancel = nullptr;
  /// Called after each level of the subdivision, from the calling thread, with the boxes
  /// enclosed so far and the largest gap of the open bounds as a fraction of its range (the
  /// search ends when it is at most `tolerance`); for a progress line. Does not change results.
  std::function<void(long, double)> progress;
};

/// One certified extremum.
struct CertifiedBound {
  /// For a maximum: no point of the cube exceeds `bound`, and `attained` is reached at `where`
  /// (bound >= attained); for a minimum the same with the inequalities reversed.
  double bound = std::numeric_limits<double>::quiet_NaN();
  double attained = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  double gap = std::numeric_limits<double>::quiet_NaN();  ///< |bound - attained|
  long boxes = 0;          ///< boxes enclosed while this bound was still open
  bool converged = false;  ///< the gap reached the tolerance (false: out of boxes)
};

/// The premise certificate.
struct PremiseCertificate {
  /// True when every box of the subdivision has w^2, v^2, h^2, d^2 > 0 and det W_3x3, det F of
  /// one sign each: the inverse kinematics and eq. (20) are defined on the whole cube.
  bool certified = false;
  /// When not certified: a point where it failed (a violating point, or the centre of a box that
  /// could not be decided at the depth limit), and which quantity.
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  std::string what;
  bool violated = false;  ///< true: the premise fails at `where` (not only undecided)
  long boxes = 0;
};

/// Everything `certify_cube` proves.
struct CertifyResult {
  /// `ok`; `invalid_input` for joint angles other than the paper's or a cube of side <= 0;
  /// `singular` when the premises are not certified (see `premises`); `cancelled`.
  Status status = Status::invalid_input;
  PremiseCertificate premises;
  /// Per element of U_y (`kUyElements` order) [mm^2].
  std::array<CertifiedBound, 6> min, max;
  /// Rod lengths A_0, A_1, A_-1 [mm]: the stroke premise holds when min.bound >= stroke_min and
  /// max.bound <= stroke_max.
  std::array<CertifiedBound, 3> rod_min, rod_max;
  bool in_stroke = false;
  /// sqrt(lambda_max(U_y)) [mm], the largest standard uncertainty: its maximum over the cube.
  CertifiedBound largest_uncertainty;
  long boxes = 0;
  double seconds = 0.0;
};

/// Certifies the premises, then bounds every element of U_y (min and max), the rod lengths and
/// sqrt(lambda_max(U_y)) over `cube` for the paper's model (`design` with its joint angles,
/// input covariance U_x [mm^2], the closed-form eq. 20). The boxes of each level are enclosed in
/// parallel; the result is the same for any thread count.
TRICEPT_INLINE CertifyResult certify_cube(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x,
                                          const Cube& cube, const CertifyOptions& options = {});

/// The same for a full error model (any geometry, any inputs): U_y by the autodiff IFT of the
/// general rod equations, over boxes with `ceres::Jet<ceres::Jet<Interval, 3>, N>`; the premise
/// det W_3x3 is det J_f_pose there.
TRICEPT_INLINE CertifyResult certify_cube(const ErrorModel& model, const Cube& cube, const CertifyOptions& options = {});

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/certify/certify.txx"
#endif
