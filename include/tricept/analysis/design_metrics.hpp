#pragma once
/// \file
/// What one candidate design achieves (layer 6, design exploration): its largest inscribed cube,
/// and over the cube it is judged on the worst largest standard uncertainty sqrt(lambda_max(U_y))
/// and the worst u(Q_z), with the stroke margin there. The quantities `tricept-unc design`
/// optimises (docs/design.md); each is what `cube`, `certify` and `sweep` report for the same
/// machine. Heavy in header-only mode (it runs the batch kernels and the autodiff route).

#include <optional>

#include <Eigen/Core>

#include "tricept/kinematics/status.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/workspace/cube.hpp"
#include "tricept/workspace/inscribed_cube.hpp"

namespace tricept {

/// A candidate machine and its inputs, and which route its uncertainty takes.
struct DesignModel {
  ErrorModel model;  ///< geometry and inputs; U_x in the inputs' units
  /// True: the paper's closed form (eq. 20) for its five inputs, on `design` (paper joint
  /// angles), U_x = model.U_x in the order (A_0, A_1, A_-1, r, R). False: the autodiff route.
  bool closed_form = false;
  CircularDesign design;
};

/// How a design is judged.
struct DesignMetricOptions {
  /// The cube the accuracy is judged on: this one (it must lie inside the workspace, with
  /// `min_margin_mm`), or when empty the design's largest inscribed cube.
  std::optional<Cube> cube;
  /// The largest cube search; its `min_margin_mm` is the margin the rods keep.
  InscribedCubeOptions inscribed;
  /// Skip the largest-cube search (`side` left 0): when no objective or constraint needs it.
  bool largest_cube = true;
  /// Points per side of the start grid of the accuracy search (corners included); the best
  /// `starts` grid points of each quantity are refined by a compass search clamped to the cube.
  int grid = 9;
  int starts = 2;
  double tolerance_mm = 1e-7;  ///< the compass search's last step [mm]
  /// Skip the accuracy when the largest cube is below this side [mm] (a violated constraint
  /// needs no more work); 0: always judge it.
  double abandon_below_side_mm = 0.0;
};

/// A design's numbers. Lengths [mm].
struct DesignMetrics {
  /// `ok`; `unreachable` when the rods at mid-stroke have no pose (no workspace to search);
  /// `out_of_stroke` when the given cube leaves the stroke (margin < min_margin_mm) or the
  /// largest cube was below `abandon_below_side_mm` (accuracy not judged); `joint_limit` when
  /// the given cube is within the strokes but leaves a joint limit; `singular`,
  /// `ill_conditioned` or `unreachable` when a point of the judged cube has no usable pose.
  Status status = Status::invalid_input;
  Cube largest;            ///< the largest inscribed cube found (side 0 when not searched)
  Cube judged;             ///< the cube the accuracy is judged on
  double margin = 0.0;     ///< the judged cube's stroke margin [mm] (rods' distance to their ends)
  /// The given cube's joint margin [rad] (`joint_margin`: +infinity for open joints; status
  /// `joint_limit` when negative).
  double joint_margin = std::numeric_limits<double>::infinity();
  bool judged_accuracy = false;  ///< false: the fields below were not computed
  double largest_sd = 0.0;       ///< max over the judged cube of sqrt(lambda_max(U_y)) [mm]
  Eigen::Vector3d largest_sd_at = Eigen::Vector3d::Zero();
  double u_z = 0.0;              ///< max over the judged cube of u(Q_z) = sqrt(U_y(z, z)) [mm]
  Eigen::Vector3d u_z_at = Eigen::Vector3d::Zero();
  double stroke = 0.0;           ///< stroke_max - stroke_min [mm]
  double cube_seconds = 0.0, accuracy_seconds = 0.0;  ///< wall time of each part [s]
};

/// Judges one design (single-threaded: `design` runs designs side by side). The accuracy search
/// is a grid of `grid`^3 points through the batch kernels (`paper_uncertainty_batch` with the
/// condition check, or `model_uncertainty_batch`), then a compass search from the best points;
/// any grid point without a usable pose (singular, ill-conditioned, unreachable) makes the
/// design `singular` etc. The maxima found are attained values (lower bounds of the true
/// maxima; `certify` bounds them from above).
TRICEPT_INLINE DesignMetrics design_metrics(const DesignModel& model, const DesignMetricOptions& options = {});

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/analysis/design_metrics.txx"
#endif
