#pragma once
/// \file
/// Definitions of `tricept/sweep/sweep.hpp`: the per-ray analysis with its Jet scratch, and the
/// three stages of the sweep. Included by that header in header-only mode, compiled once by
/// src/lib/sweep.cpp otherwise.

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <numeric>
#include <optional>

#include "tricept/autodiff/jet.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/support/compass.hpp"
#include "tricept/support/roots.hpp"
#include "tricept/support/parallel.hpp"
#include "tricept/support/probe_memo.hpp"
#include "tricept/sweep/functions.txx"
#include "tricept/sweep/sweep.hpp"

namespace tricept {

namespace detail {

/// The per-ray work: samples, brackets, polishing. One per thread task (owns scratch space).
class RayAnalyser {
 public:
  RayAnalyser(const SweepModel& model, const Geometry<ceres::Jet<double, 1>>& geometry_jet, const Cube& cube,
              const SweepOptions& options)
      : model_(model), geometry_jet_(geometry_jet), cube_(cube), options_(options),
        samples_(static_cast<std::size_t>(std::max(options.samples, 2))), z_(samples_.size()) {}

  long evaluations = 0;
  long rays = 0;

  /// Extremes of the functions `ids` along the ray (alpha, beta); false when it misses the cube.
  /// `polish`: refine the stationary points (else the samples and end points only).
  bool analyse(double alpha, double beta, const int* ids, int count, bool polish, double* min_value,
               double* min_z, double* max_value, double* max_z) {
    ++rays;
    const int only = count == 1 ? ids[0] : -1;  // one function: evaluate it alone
    const PoseTrig<double> t = trig_of(Pose<double>{alpha, beta, 0.0});
    const auto interval = ray_cube_interval(cube_, t, model_.model.geometry.tool);
    if (!interval) return false;
    const auto [z0, z1] = *interval;
    const std::size_t n = z1 > z0 ? samples_.size() : 1;
    for (std::size_t j = 0; j < n; ++j) {
      z_[j] = n == 1 ? z0 : z0 + (z1 - z0) * static_cast<double>(j) / static_cast<double>(n - 1);
      if (j == n - 1 && n > 1) z_[j] = z1;
      evaluate(t, z_[j], samples_[j], only);
    }
    for (int c = 0; c < count; ++c) {
      const int f = ids[c];
      double lo = samples_[0].value[f], hi = lo, zlo = z_[0], zhi = z_[0];
      for (std::size_t j = 1; j < n; ++j) {
        const double v = samples_[j].value[f];
        if (v < lo) { lo = v; zlo = z_[j]; }
        if (v > hi) { hi = v; zhi = z_[j]; }
      }
      if (polish) {
        for (std::size_t j = 0; j + 1 < n; ++j) {
          const double s0 = samples_[j].slope[f], s1 = samples_[j + 1].slope[f];
          if (!((s0 < 0.0 && s1 > 0.0) || (s0 > 0.0 && s1 < 0.0))) continue;
          const double zr = bracketed_root(
              [&](double z) {
                evaluate(t, z, scratch_, only < 0 ? f : only);
                return scratch_.slope[f];
              },
              z_[j], z_[j + 1], s0, s1, options_.z_tolerance);
          evaluate(t, zr, scratch_, only < 0 ? f : only);
          const double v = scratch_.value[f];
          if (v < lo) { lo = v; zlo = zr; }
          if (v > hi) { hi = v; zhi = zr; }
        }
      }
      min_value[c] = lo;
      min_z[c] = zlo;
      max_value[c] = hi;
      max_z[c] = zhi;
    }
    return true;
  }

 private:
  void evaluate(const PoseTrig<double>& t, double z, FunctionValues& out, int only) {
    ++evaluations;
    detail::evaluate_sweep_functions(model_, geometry_jet_, t, z, out, only);
  }

  const SweepModel& model_;
  const Geometry<ceres::Jet<double, 1>>& geometry_jet_;
  const Cube& cube_;
  const SweepOptions& options_;
  std::vector<FunctionValues> samples_;
  std::vector<double> z_;
  FunctionValues scratch_{};
};

}  // namespace detail

TRICEPT_INLINE SweepSetup prepare_sweep(const SweepModel& model, const Cube& cube, const SweepOptions& options) {
  SweepSetup setup;
  if (!(cube.side > 0.0) || options.grid < 2 || options.samples < 2) return setup;
  if (model.closed_form && !has_paper_joint_angles(model.design)) return setup;
  setup.geometry = model.model.geometry;
  for (int k = 0; k < 8; ++k) {
    const Status s = inverse_kinematics(setup.geometry, cube.corner(k)).status;
    if (!has_pose(s)) {
      setup.status = s;
      return setup;
    }
  }
  const auto domain = ray_domain(setup.geometry, cube);
  if (!domain) {
    setup.status = Status::unreachable;
    return setup;
  }
  setup.domain = *domain;
  setup.n = options.grid;
  setup.d_alpha = (domain->alpha_max - domain->alpha_min) / setup.n;
  setup.d_beta = (domain->beta_max - domain->beta_min) / setup.n;
  setup.status = Status::ok;
  return setup;
}

namespace detail {

/// Serialises calls of the progress callback and counts the work done.
class Progress {
 public:
  Progress(const SweepOptions& options, long total) : callback_(options.progress), total_(total) {}
  void tick() {
    if (!callback_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    callback_(++done_, total_);
  }

 private:
  const std::function<void(long, long)>& callback_;
  long total_, done_ = 0;
  std::mutex mutex_;
};

}  // namespace detail

namespace detail {

/// `ray_grid` with the Jet geometry prepared and a progress counter.
inline RayGrid ray_grid(const SweepSetup& setup, const SweepModel& model, const Geometry<ceres::Jet<double, 1>>& geometry_jet,
                        const Cube& cube, const SweepOptions& options, bool polish, Progress* progress) {
  const int F = model.count();
  std::vector<int> all(static_cast<std::size_t>(F));
  std::iota(all.begin(), all.end(), 0);
  const int n = setup.n;
  RayGrid grid;
  grid.rays.resize(static_cast<std::size_t>(n * n));
  parallel_for(n, options.threads, [&](int i) {
    RayAnalyser ray(model, geometry_jet, cube, options);
    for (int j = 0; j < n; ++j) {
      RayGrid::Ray& g = grid.rays[static_cast<std::size_t>(i * n + j)];
      for (auto* v : {&g.lo, &g.zlo, &g.hi, &g.zhi}) v->assign(static_cast<std::size_t>(F), 0.0);
      const long before = ray.evaluations;
      g.hit = ray.analyse(setup.alpha(i), setup.beta(j), all.data(), F, polish, g.lo.data(), g.zlo.data(), g.hi.data(),
                          g.zhi.data());
      g.evaluations = ray.evaluations - before;
    }
    if (progress) progress->tick();
  }, options.cancel);
  for (const RayGrid::Ray& g : grid.rays) {
    grid.hits += g.hit ? 1 : 0;
    grid.evaluations += g.evaluations;
  }
  return grid;
}

}  // namespace detail

TRICEPT_INLINE RayGrid ray_grid(const SweepSetup& setup, const SweepModel& model, const Cube& cube,
                                const SweepOptions& options, bool polish) {
  detail::Progress progress(options, setup.n);
  return detail::ray_grid(setup, model, detail::sweep_geometry_jet(model), cube, options, polish, &progress);
}

namespace detail {

/// The refinement of one function f in one sense: stages 2 and 3 of the sweep, with its own ray
/// analyser (scratch space) over the shared, read-only grid of stage 1.
class ExtremumSearch {
 public:
  ExtremumSearch(const SweepSetup& setup, const SweepModel& model, const Geometry<ceres::Jet<double, 1>>& geometry_jet,
                 const Cube& cube, const SweepOptions& options, int f, bool want_max)
      : setup_(setup), model_(model), geometry_jet_(geometry_jet), cube_(cube), options_(options), f_(f),
        want_max_(want_max), ray_(model, geometry_jet, cube, options) {}

  /// Stage 2, then stage 3: the extremum, and the work it took.
  Extremum run(const RayGrid& grid, long& rays, long& evaluations) {
    const Pose<double> start = best_ray_pose(grid);
    // Stage 3: the cube's faces are not aligned with (alpha, beta), so an extremum on an edge or
    // a corner can stall the search above on a kink. In Q they are: a compass search along the
    // axes, clamped to the cube, converges there too; from the ray's end point, and from the
    // best corner (the rays that only touch the cube end at its corners, where the grid of ray
    // centres is coarsest), keeping the better.
    Eigen::Vector3d Q = end_point(start, setup_.geometry.tool).cwiseMax(cube_.lower()).cwiseMin(cube_.upper());
    Pose<double> pose;
    double h = polish(Q, pose);
    Eigen::Vector3d Q_corner = cube_.corner(best_corner());
    Pose<double> pose_corner;
    const double h_corner = polish(Q_corner, pose_corner);
    if (h_corner < h) {
      h = h_corner;
      Q = Q_corner;
      pose = pose_corner;
    }
    rays = ray_.rays;
    evaluations = ray_.evaluations;
    return Extremum{want_max_ ? -h : h, pose, Q};
  }

 private:
  /// Stage 2: from the best `starts` grid rays, a compass search in (alpha, beta) of the
  /// polished per-ray extremum; the pose (alpha, beta, z) of the best.
  Pose<double> best_ray_pose(const RayGrid& grid) {
    const int n = setup_.n;
    std::vector<int> order;
    for (int k = 0; k < n * n; ++k)
      if (grid.rays[static_cast<std::size_t>(k)].hit) order.push_back(k);
    const auto key = [&](int k) {
      const RayGrid::Ray& g = grid.rays[static_cast<std::size_t>(k)];
      return want_max_ ? -g.hi[static_cast<std::size_t>(f_)] : g.lo[static_cast<std::size_t>(f_)];
    };
    const std::size_t starts = std::min<std::size_t>(static_cast<std::size_t>(std::max(options_.starts, 1)), order.size());
    std::partial_sort(order.begin(), order.begin() + static_cast<long>(starts), order.end(), [&](int x, int y) {
      const double kx = key(x), ky = key(y);
      return kx < ky || (kx == ky && x < y);
    });
    double best = std::numeric_limits<double>::infinity();
    Pose<double> best_pose;
    const auto objective = [&](const Eigen::Vector2d& ab, double& z) { return along_ray(ab[0], ab[1], z); };
    for (std::size_t s = 0; s < starts; ++s) {
      Eigen::Vector2d ab(setup_.alpha(order[s] / n), setup_.beta(order[s] % n));
      double z = 0;
      double h = objective(ab, z);
      compass_search(ab, h, z, Eigen::Vector2d(setup_.d_alpha, setup_.d_beta), options_.angle_tolerance, 4000, objective,
                     Unbounded{}, [&] { return !cancelled(options_.cancel); });
      if (h < best) {
        best = h;
        best_pose = Pose<double>{ab[0], ab[1], z};
      }
    }
    return best_pose;
  }

  /// The objective of stage 2: the polished extremum along the ray (alpha, beta), sign-flipped
  /// for a maximum, and its z; infinite for a ray that misses the cube.
  double along_ray(double alpha, double beta, double& z) {
    return rays_seen_(Eigen::Vector2d(alpha, beta), z, [&](double& z_new) {
      double lo, zlo, hi, zhi;
      if (!ray_.analyse(alpha, beta, &f_, 1, true, &lo, &zlo, &hi, &zhi)) return std::numeric_limits<double>::infinity();
      z_new = want_max_ ? zhi : zlo;
      return want_max_ ? -hi : lo;
    });
  }

  /// The objective of stage 3: the function at the end point P (sign-flipped for a maximum) and
  /// its pose; infinite where P has no pose.
  double at_point(const Eigen::Vector3d& P, Pose<double>& pose) {
    return points_seen_(P, pose, [&](Pose<double>& pose_new) {
      const InverseResult<double> ik = inverse_kinematics(setup_.geometry, P);
      if (!has_pose(ik.status)) return std::numeric_limits<double>::infinity();
      pose_new = ik.pose;
      ++ray_.evaluations;
      evaluate_sweep_functions(model_, geometry_jet_, ik.trig, ik.pose.z, values_, f_);
      return want_max_ ? -values_.value[static_cast<std::size_t>(f_)] : values_.value[static_cast<std::size_t>(f_)];
    });
  }

  /// The corner of the cube with the best value.
  int best_corner() {
    int best = 0;
    double h_best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 8; ++k) {
      Pose<double> pose;
      const double h = at_point(cube_.corner(k), pose);
      if (h < h_best) {
        h_best = h;
        best = k;
      }
    }
    return best;
  }

  /// Compass search along the axes from P, clamped to the cube; P and pose end at the optimum.
  double polish(Eigen::Vector3d& P, Pose<double>& pose) {
    double h = at_point(P, pose);
    const double step = std::max(setup_.d_alpha, setup_.d_beta) * P.norm();
    compass_search(P, h, pose, Eigen::Vector3d::Constant(step).eval(), options_.point_tolerance,
                   std::numeric_limits<int>::max(), [&](const Eigen::Vector3d& C, Pose<double>& pc) { return at_point(C, pc); },
                   ClampToBox{cube_.lower(), cube_.upper()}, [&] { return !cancelled(options_.cancel); });
    return h;
  }

  const SweepSetup& setup_;
  const SweepModel& model_;
  const Geometry<ceres::Jet<double, 1>>& geometry_jet_;
  const Cube& cube_;
  const SweepOptions& options_;
  const int f_;
  const bool want_max_;
  RayAnalyser ray_;
  FunctionValues values_{};
  ProbeMemo<2, double> rays_seen_;         ///< stage 2: (alpha, beta) -> the objective and its z
  ProbeMemo<3, Pose<double>> points_seen_;  ///< stage 3: Q -> the objective and its pose
};

}  // namespace detail

TRICEPT_INLINE SweepResult sweep_cube(const SweepModel& model, const Cube& cube, const SweepOptions& options) {
  SweepResult result;
  const SweepSetup setup = prepare_sweep(model, cube, options);
  result.status = setup.status;
  if (setup.status != Status::ok) return result;
  result.domain = setup.domain;
  const Geometry<ceres::Jet<double, 1>> geometry_jet = detail::sweep_geometry_jet(model);
  const int F = model.count();
  result.min.resize(static_cast<std::size_t>(F));
  result.max.resize(static_cast<std::size_t>(F));
  detail::Progress progress(options, setup.n + 2 * F);

  // Stage 1: the grid of rays, samples only; it chooses where to start the refinement.
  const RayGrid grid = detail::ray_grid(setup, model, geometry_jet, cube, options, false, &progress);
  result.grid_rays = grid.hits;
  result.evaluations = grid.evaluations;
  result.rays = static_cast<long>(grid.rays.size());
  if (cancelled(options.cancel)) {
    result.status = Status::cancelled;
    return result;
  }
  if (result.grid_rays == 0) {
    result.status = Status::unreachable;
    return result;
  }
  // Stages 2 and 3, for each function and sense (task 2 f: minimum, 2 f + 1: maximum).
  struct Task {
    Extremum best;
    long rays = 0, evaluations = 0;
  };
  std::vector<Task> tasks(2 * F);
  parallel_for(2 * F, options.threads, [&](int task) {
    Task& out = tasks[static_cast<std::size_t>(task)];
    detail::ExtremumSearch search(setup, model, geometry_jet, cube, options, task / 2, task % 2 == 1);
    out.best = search.run(grid, out.rays, out.evaluations);
    progress.tick();
  }, options.cancel);
  if (cancelled(options.cancel)) {
    result.status = Status::cancelled;
    return result;
  }
  for (int task = 0; task < 2 * F; ++task) {
    const Task& t = tasks[static_cast<std::size_t>(task)];
    (task % 2 == 1 ? result.max : result.min)[static_cast<std::size_t>(task / 2)] = t.best;
    result.rays += t.rays;
    result.evaluations += t.evaluations;
  }
  result.status = Status::ok;
  return result;
}

TRICEPT_INLINE void base_method_bounds(const SweepResult& sweep, const SweepModel& model, Eigen::Matrix3d& lower,
                                       Eigen::Matrix3d& upper) noexcept {
  lower.setZero();
  upper.setZero();
  for (int e = 0; e < 6; ++e) {
    const auto [k, l] = kUyElements[e];
    double lo = 0.0, hi = 0.0;
    for (std::size_t b = 0; b < model.base.size(); ++b) {
      const double w = model.model.U_x(model.base[b].first, model.base[b].second);
      const double mn = sweep.min[kBaseOffset + 6 * b + static_cast<std::size_t>(e)].value;
      const double mx = sweep.max[kBaseOffset + 6 * b + static_cast<std::size_t>(e)].value;
      lo += w >= 0.0 ? w * mn : w * mx;
      hi += w >= 0.0 ? w * mx : w * mn;
    }
    lower(k, l) = lower(l, k) = lo;
    upper(k, l) = upper(l, k) = hi;
  }
}

TRICEPT_INLINE SweepResult sweep_cube(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x,
                                      const Cube& cube, const SweepOptions& options) {
  return sweep_cube(paper_sweep_model(design, U_x), cube, options);
}

TRICEPT_INLINE void base_method_bounds(const SweepResult& sweep, const Eigen::Matrix<double, 5, 5>& U_x,
                                       Eigen::Matrix3d& lower, Eigen::Matrix3d& upper) {
  SweepModel m;
  m.model.U_x = U_x;
  m.base.assign(kBaseMatrices.begin(), kBaseMatrices.end());
  base_method_bounds(sweep, m, lower, upper);
}

TRICEPT_INLINE void direct_method_bounds(const SweepResult& sweep, Eigen::Matrix3d& lower, Eigen::Matrix3d& upper) noexcept {
  for (int e = 0; e < 6; ++e) {
    const auto [k, l] = kUyElements[e];
    lower(k, l) = lower(l, k) = sweep.min[kDirectOffset + e].value;
    upper(k, l) = upper(l, k) = sweep.max[kDirectOffset + e].value;
  }
}

}  // namespace tricept
