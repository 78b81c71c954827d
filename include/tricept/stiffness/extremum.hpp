#pragma once
/// \file
/// The extremum of a function of the stiffness over a box of end points (issue 53): the smallest
/// translational stiffness, the largest deflection under loads. A grid of grid^3 points (in
/// parallel, every point its own slot: the same result for any thread count), then a compass
/// search (support/compass.hpp, the sweep's) inside the box from the grid's three best points,
/// until every step is at most `tolerance`; the best of the three.

#include <algorithm>
#include <atomic>
#include <limits>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/stiffness/stiffness.hpp"
#include "tricept/support/compass.hpp"
#include "tricept/support/parallel.hpp"

namespace tricept {

/// Where the search ended.
struct StiffnessSearch {
  /// ok; else the status of the first grid point (in index order) whose stiffness is not
  /// usable (out of stroke, unreachable, singular), at `failed_at`: nothing searched.
  Status status = Status::invalid_input;
  Eigen::Vector3d failed_at = Eigen::Vector3d::Zero();
  Eigen::Vector3d at = Eigen::Vector3d::Zero();  ///< the minimiser [mm]
  double value = 0.0;       ///< the objective there
  double grid_value = 0.0;  ///< the grid's smallest
  bool converged = false;   ///< every step fell to the tolerance
  long evaluations = 0;     ///< of the stiffness, grid and searches
};

/// Minimises objective(PoseStiffness) (or objective(PoseStiffness, Q), Q the end point [mm]) over
/// the box [lo, hi] (each objective call gets a usable stiffness: status ok). `cancel`: no new grid point or search step once set (the caller checks).
template <class Objective>
StiffnessSearch minimise_stiffness_over_box(const Geometry<double>& g, const StiffnessParameters& springs,
                                            const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int grid, int threads,
                                            Objective&& objective, double tolerance = 1e-4,
                                            const std::atomic<bool>* cancel = nullptr) {
  StiffnessSearch out;
  const auto value_of = [&](const PoseStiffness& k, const Eigen::Vector3d& Q) {
    if constexpr (std::is_invocable_v<Objective&, const PoseStiffness&, const Eigen::Vector3d&>)
      return objective(k, Q);
    else
      return objective(k);
  };
  const int n = std::max(grid, 2), total = n * n * n;
  const auto grid_point = [&](int index) {
    const Eigen::Vector3d t(index % n, (index / n) % n, index / (n * n));
    return Eigen::Vector3d(lo + (hi - lo).cwiseProduct(t / (n - 1)));
  };
  std::vector<double> value(static_cast<std::size_t>(total));
  std::vector<Status> status(static_cast<std::size_t>(total), Status::cancelled);
  parallel_for(
      total, threads,
      [&](int index) {
        const Eigen::Vector3d Q = grid_point(index);
        const PoseStiffness k = pose_stiffness(g, springs, Q);
        status[static_cast<std::size_t>(index)] = k.status;
        value[static_cast<std::size_t>(index)] = k.status == Status::ok ? value_of(k, Q) : 0.0;
      },
      cancel);
  for (int index = 0; index < total; ++index)
    if (status[static_cast<std::size_t>(index)] != Status::ok) {
      out.status = status[static_cast<std::size_t>(index)];
      out.failed_at = grid_point(index);
      return out;
    }
  std::vector<int> order(static_cast<std::size_t>(total));
  for (int i = 0; i < total; ++i) order[static_cast<std::size_t>(i)] = i;
  const int starts = std::min(3, total);
  std::partial_sort(order.begin(), order.begin() + starts, order.end(), [&](int a, int b) {
    const double va = value[static_cast<std::size_t>(a)], vb = value[static_cast<std::size_t>(b)];
    return va < vb || (va == vb && a < b);
  });
  struct Polished {
    Eigen::Vector3d x;
    double h = 0.0;
    bool converged = false;
    long evaluations = 0;
  };
  std::vector<Polished> polished(static_cast<std::size_t>(starts));
  parallel_for(
      starts, threads,
      [&](int s) {
        Polished& p = polished[static_cast<std::size_t>(s)];
        const int start = order[static_cast<std::size_t>(s)];
        p.x = grid_point(start);
        p.h = value[static_cast<std::size_t>(start)];
        int payload = 0;
        const auto f = [&](const Eigen::Vector3d& x, int&) {
          ++p.evaluations;
          const PoseStiffness k = pose_stiffness(g, springs, x);
          return k.status == Status::ok ? value_of(k, x) : std::numeric_limits<double>::infinity();
        };
        constexpr int kMaxIterations = 10000;
        compass_search<3>(p.x, p.h, payload, Eigen::Vector3d((hi - lo) / (n - 1)), tolerance, kMaxIterations, f,
                          ClampToBox{lo, hi}, [&] { return !cancelled(cancel); });
        // Each iteration evaluates 6 candidates: fewer than the cap's means every step fell to the
        // tolerance, or the search was cancelled (which the caller checks).
        p.converged = p.evaluations < 6L * kMaxIterations;
      },
      cancel);
  std::size_t best = 0;
  out.evaluations = total;
  for (std::size_t s = 0; s < polished.size(); ++s) {
    out.evaluations += polished[s].evaluations;
    if (polished[s].h < polished[best].h) best = s;
  }
  out.status = Status::ok;
  out.at = polished[best].x;
  out.value = polished[best].h;
  out.grid_value = value[static_cast<std::size_t>(order[0])];
  out.converged = polished[best].converged;
  return out;
}

}  // namespace tricept
