#pragma once
/// \file
/// The paper's workspace sweep (section 4), done numerically and converged: rays of fixed
/// (alpha, beta) through the cube; along each ray the stationary points in z of every function
/// (sign changes of d/dz from a Jet, polished by a bracketing root finder) and the ray's end
/// points; then a compass search in (alpha, beta) from the best grid rays, so the extrema do not
/// depend on the grid. The definitions are in `sweep.txx` (header-only mode includes it,
/// compiled mode links it: `tricept/support/compiled.hpp`).

#include <atomic>
#include <functional>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "tricept/kinematics/status.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/sweep/functions.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept {

/// Settings of the sweep.
struct SweepOptions {
  int grid = 48;                   ///< rays per side of the (alpha, beta) grid
  int samples = 16;                ///< samples per ray that bracket the stationary points
  int threads = 0;                 ///< 0: all cores; results are identical for any count
  int starts = 2;                  ///< best grid rays refined per function and sense
  double angle_tolerance = 1e-8;   ///< compass search in (alpha, beta) stops below this step [rad]
  double point_tolerance = 1e-9;   ///< final compass search in Q stops below this step [mm]
  double z_tolerance = 1e-9;       ///< the root finder on d/dz (TOMS 748) stops below this bracket [mm]
  /// Called after each unit of work with (done, total), from worker threads but never two at
  /// once; for a progress bar. Does not change the results.
  std::function<void(long, long)> progress;
  /// When set (e.g. by a signal handler), the sweep stops soon with `Status::cancelled`.
  const std::atomic<bool>* cancel = nullptr;
};

/// Where a function takes an extreme value over the cube.
struct Extremum {
  double value = std::numeric_limits<double>::quiet_NaN();
  Pose<double> pose;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< Q [mm]
};

/// Extrema of every sweep function (layout of `tricept/sweep/functions.hpp`) over the cube.
struct SweepResult {
  /// `ok`; `invalid_input` for a cube of side <= 0 (or the closed form without the paper's
  /// joint angles);
  /// `unreachable` or `singular` when a corner of the cube has no inverse kinematics.
  Status status = Status::invalid_input;
  std::vector<Extremum> min, max;  ///< per function of the model's layout (`SweepModel`)
  AngleBox domain{};
  long grid_rays = 0;      ///< rays of the grid that cross the cube
  long rays = 0;           ///< ray analyses in all (grid and refinement)
  long evaluations = 0;    ///< evaluations of the function vector (each: A, dA/dz, all functions)
};

/// What the sweep and the maps share: checks, the geometry with Jet scalars, the ray domain.
struct SweepSetup {
  /// `ok`; `invalid_input` for a cube of side <= 0, or a grid or sample count below 2;
  /// `unreachable` or `singular` when a corner of the cube has no inverse kinematics.
  Status status = Status::invalid_input;
  Geometry<double> geometry;
  AngleBox domain{};
  int n = 0;                         ///< grid rays per side
  double d_alpha = 0, d_beta = 0;    ///< grid spacing [rad]
  double alpha(int i) const noexcept { return domain.alpha_min + (i + 0.5) * d_alpha; }
  double beta(int j) const noexcept { return domain.beta_min + (j + 0.5) * d_beta; }
};

/// Checks the model, the cube (every corner reachable) and the options, and lays out the grid of rays.
TRICEPT_INLINE SweepSetup prepare_sweep(const SweepModel& model, const Cube& cube, const SweepOptions& options);

/// The extremes of every sweep function along each ray of the grid (the paper's per-ray
/// intervals, its Figures 3-10). Ray (i, j) is at index i n + j.
struct RayGrid {
  struct Ray {
    bool hit = false;  ///< the ray crosses the cube
    std::vector<double> lo, zlo, hi, zhi;  ///< per function: min, its z, max, its z
    long evaluations = 0;
  };
  std::vector<Ray> rays;
  long hits = 0;
  long evaluations = 0;
};

/// Analyses every ray of the grid: samples only (`polish` false, to choose where the sweep
/// refines), or with every stationary point polished (`polish` true, for the maps). Reports
/// progress through `options.progress` (one unit per grid row).
TRICEPT_INLINE RayGrid ray_grid(const SweepSetup& setup, const SweepModel& model, const Cube& cube,
                                const SweepOptions& options, bool polish);

/// The workspace sweep of every function of `model` over the cube.
TRICEPT_INLINE SweepResult sweep_cube(const SweepModel& model, const Cube& cube, const SweepOptions& options = {});

/// The paper's model (its five inputs, closed form): `sweep_cube` of `paper_sweep_model`.
TRICEPT_INLINE SweepResult sweep_cube(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x,
                                      const Cube& cube, const SweepOptions& options = {});

/// The paper's base-matrix enclosure of U_y (eq. 24): for element (k, l), the sum over the base
/// matrices of weight times the base extremum, where the weight of E_ii is U_x(i, i) and of
/// E_ij (i < j) is U_x(i, j); a negative weight takes the base maximum into the lower bound.
/// Conservative: it contains the true range of U_y over the cube, and is wider. The model must
/// have a base matrix for every nonzero of U_x (`general_sweep_model` with base matrices).
TRICEPT_INLINE void base_method_bounds(const SweepResult& sweep, const SweepModel& model, Eigen::Matrix3d& lower,
                                       Eigen::Matrix3d& upper) noexcept;

/// `base_method_bounds` for the paper's model.
TRICEPT_INLINE void base_method_bounds(const SweepResult& sweep, const Eigen::Matrix<double, 5, 5>& U_x,
                                       Eigen::Matrix3d& lower, Eigen::Matrix3d& upper);

/// The true range of U_y over the cube (the direct method).
TRICEPT_INLINE void direct_method_bounds(const SweepResult& sweep, Eigen::Matrix3d& lower, Eigen::Matrix3d& upper) noexcept;

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/sweep/sweep.txx"
#endif
