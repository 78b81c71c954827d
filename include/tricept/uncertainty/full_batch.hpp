#pragma once
/// \file
/// Any uncertainty model (the full error model's 31 deviations through its inputs, thermal and
/// correlated ones included) at many end points at once (layer 3): the batch inverse
/// kinematics, the sensitivity with its derivatives written out (`full_sensitivity_explicit`),
/// the singularity and condition checks of the scalar route, A = J_Q_theta D and eq. (21),
/// with a SIMD batch of points as the scalar. Into the caller's arrays (`UncertaintyBatchView`);
/// a point without a result has zeros, never a NaN.
///
/// Eq. (21) through a factor of the input covariance prepared once (`PropagationFactor`):
/// U_x = F W F^T with W diagonal, so U_y = sum_j w_j c_j c_j^T with c_j = A f_j, each c_j from
/// F's nonzeros. Independent inputs: F = I, W = diag(U_x), the scalar route's
/// sum_c U_x(c, c) a_c a_c^T. Correlated ones: F the pivoted Cholesky factor of U_x, W = I
/// (`covariance_factor`), m (m + 1) / 2 nonzeros at most where A U_x A^T costs 3 m^2.
///
/// Entry point `model_uncertainty_batch` (tricept/batch.hpp); `detail::model_uncertainty_lanes<Arch>`
/// is the kernel for one architecture.

#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "tricept/kinematics/batch_kinematics.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/uncertainty/batch_uncertainty.hpp"
#include "tricept/uncertainty/full_sensitivity_explicit.hpp"
#include "tricept/uncertainty/propagation_factor.hpp"
#include "tricept/uncertainty/sensitivity.hpp"

namespace tricept {
namespace detail {

/// The model for points [begin, end): `model_uncertainty_batch` for one architecture. `finite`
/// and `calibrated` as in `inverse_kinematics_lanes`; `singular_ratio` as `full_sensitivity_at_pose`.
template <class Arch>
void model_uncertainty_lanes(const Geometry<double>& nominal, bool finite, bool calibrated, const PropagationFactor& prop,
                             double singular_ratio, double* scratch, const PointsSoA& P, const UncertaintyBatchView& out,
                             std::size_t begin, std::size_t end) noexcept {
  using B = simd::Batch<Arch>;
  using M = simd::Mask<Arch>;
  using V3 = Eigen::Matrix<B, 3, 1>;
  constexpr std::size_t W = B::size;
  const Geometry<B> g = geometry_cast<B>(nominal);
  const B zero(0.0);
  const std::size_t m = static_cast<std::size_t>(prop.inputs);
  // A's columns, lane-wise: A[(3 j + row) W + lane], aligned for the batch.
  const std::size_t align = Arch::alignment() / sizeof(double);
  double* const A = scratch + (align - reinterpret_cast<std::uintptr_t>(scratch) / sizeof(double) % align) % align;
  const ConditionNeed need = out.condition.empty() ? ConditionNeed::verdict : ConditionNeed::value;
  for (std::size_t at = begin; at < end; at += W) {
    const std::size_t n = end - at < W ? end - at : W;
    const InverseLanes<Arch> ik = inverse_lanes<Arch>(g, finite, calibrated, load_points<Arch>(P, at, n), false);
    const M posed = ik.posed();
    Eigen::Matrix<B, 3, kParameterCount> J;
    Eigen::Matrix<B, 3, 3> J_f_pose;
    full_sensitivity_explicit(g, ik.trig, ik.z, ik.rods, ik.commanded, J, J_f_pose);
    const M singular = posed && hadamard_singular_lanes<Arch>(J_f_pose, singularity_lever_lanes<Arch>(g, ik.z), singular_ratio, posed);
    M j_finite(true);
    for (int k = 0; k < 3 * kParameterCount; ++k) j_finite = j_finite && simd::finite(J.data()[k]);
    const M overflow = posed && !singular && !j_finite;

    // A = J D, a column at a time (D's nonzeros in column order), into the scratch.
    for (std::size_t e = 0, col = 0; col < m; ++col) {
      V3 a = V3::Constant(zero);
      for (; e < prop.direction_count && static_cast<std::size_t>(prop.directions[e].column) == col; ++e)
        a += B(prop.directions[e].value) * J.col(prop.directions[e].row);
      for (int row = 0; row < 3; ++row) a[row].store_aligned(A + (3 * col + static_cast<std::size_t>(row)) * W);
    }
    // U_y = sum_j w_j c_j c_j^T, c_j = A f_j (F's nonzeros in column order).
    B U[6] = {zero, zero, zero, zero, zero, zero};  // xx, yy, zz, xy, xz, yz
    for (std::size_t c = 0, e = 0; c < prop.column_count; ++c) {
      const int column = prop.factor[e].column;
      const std::size_t last = prop.column_end[c];
      V3 v;
      if (last == e + 1) {
        // One term (every column of independent inputs): the partial sums below would add
        // zeros to it, which changes the sign of a zero at most, and no element of U_y (each a
        // sum from +0).
        const PropagationFactor::Term& t = prop.factor[e++];
        const B f(t.value);
        const double* a = A + 3 * static_cast<std::size_t>(t.row) * W;
        v = V3(f * B::load_aligned(a), f * B::load_aligned(a + W), f * B::load_aligned(a + 2 * W));
      } else {
        // Four partial sums: a column of a dense factor has up to m terms, and one chain of
        // dependent additions would wait on each (the latency, not the throughput, bound).
        V3 c0 = V3::Constant(zero), c1 = c0, c2 = c0, c3 = c0;
        const auto add = [&](V3& c, const PropagationFactor::Term& t) {
          const B f(t.value);
          const double* a = A + 3 * static_cast<std::size_t>(t.row) * W;
          c[0] += f * B::load_aligned(a);
          c[1] += f * B::load_aligned(a + W);
          c[2] += f * B::load_aligned(a + 2 * W);
        };
        for (; e + 4 <= last; e += 4) {
          add(c0, prop.factor[e]);
          add(c1, prop.factor[e + 1]);
          add(c2, prop.factor[e + 2]);
          add(c3, prop.factor[e + 3]);
        }
        for (; e < last; ++e) add(c0, prop.factor[e]);
        v = (c0 + c1) + (c2 + c3);
      }
      const B w(prop.weight[column]);
      U[0] += w * (v[0] * v[0]);
      U[1] += w * (v[1] * v[1]);
      U[2] += w * (v[2] * v[2]);
      U[3] += w * (v[0] * v[1]);
      U[4] += w * (v[0] * v[2]);
      U[5] += w * (v[1] * v[2]);
    }
    Eigen::Matrix<B, 3, 3> U_y;
    U_y << U[0], U[3], U[4], U[3], U[1], U[5], U[4], U[5], U[2];
    const M relevant = posed && !singular && !overflow;
    const auto [kappa, lambda_max] = condition_and_largest_lanes<Arch>(
        J.template middleCols<3>(parameter::rod_offset(0)).eval(), U_y, need, !out.largest.empty(), relevant);
    const M ill = relevant && !(kappa <= B(kMaxCondition));
    const M good = relevant && !ill;

    store_uncertainty_lanes<Arch>(ik, singular, overflow, ill, good, U_y, lambda_max, kappa, out, at, n);
    if (!out.sensitivity.empty()) {
      // Point by point, row-major: consecutive stores (the scratch read across is in L1).
      bool has[W];
      simd::store_mask(good, has);
      for (std::size_t k = 0; k < n; ++k) {
        double* row_major = out.sensitivity.data() + (at + k) * 3 * m;
        for (std::size_t row = 0; row < 3; ++row)
          for (std::size_t col = 0; col < m; ++col) row_major[row * m + col] = has[k] ? A[(3 * col + row) * W + k] : 0.0;
      }
    }
  }
}

}  // namespace detail
}  // namespace tricept
