#pragma once
/// \file
/// The inverse kinematics over many points at once (layer 2): the same branch-free building
/// blocks as `inverse_kinematics` (`inverse_squares`, `inverse_trig`, `rod_lengths`,
/// `commanded_of_joint_lengths`, `rods_in_stroke`'s comparisons) with a SIMD batch of points as
/// the scalar, and the per-point statuses as lane masks. Structure-of-arrays in and out, into the
/// caller's arrays: no allocation, never a NaN out (a failed point's results are zero, as the
/// scalar path's). Results equal the scalar path's to a few ulps (tests/test_batch.cpp).
///
/// Entry points: `inverse_kinematics_batch` (tricept/batch.hpp), which picks the widest
/// instruction set the CPU has in compiled mode (AVX2 + FMA, else SSE2) and the compiler's in
/// header-only mode; `detail::inverse_kinematics_lanes<Arch>` is the kernel for one architecture.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/support/simd.hpp"

namespace tricept {

/// End points Q [mm] in the fixed frame, structure of arrays: point k is (x[k], y[k], z[k]).
struct PointsSoA {
  std::span<const double> x, y, z;
  std::size_t size() const noexcept { return x.size(); }
  /// True when the three arrays have the same length.
  bool consistent() const noexcept { return y.size() == x.size() && z.size() == x.size(); }
};

/// Where `inverse_kinematics_batch` writes point k's results: element k of each array. `status`
/// is required; an empty array is not written (results not wanted); any other must hold at
/// least as many elements as there are points.
struct InverseBatchView {
  std::span<Status> status;
  std::span<double> alpha, beta, z;             ///< the pose [rad, rad, mm]
  std::array<std::span<double>, kRodCount> rods;       ///< joint-to-joint lengths A_0, A_1, A_-1 [mm]
  std::array<std::span<double>, kRodCount> commanded;  ///< the lengths to command [mm]
  std::span<std::uint8_t> in_stroke;            ///< bit i set: rod i within its stroke
};

/// Owning storage for `InverseBatchView` (one allocation per array, at `resize`).
struct InverseBatch {
  std::vector<Status> status;
  std::vector<double> alpha, beta, z;
  std::array<std::vector<double>, kRodCount> rods, commanded;
  std::vector<std::uint8_t> in_stroke;
  void resize(std::size_t n) {
    status.resize(n);
    alpha.resize(n);
    beta.resize(n);
    z.resize(n);
    for (int i = 0; i < kRodCount; ++i) {
      rods[i].resize(n);
      commanded[i].resize(n);
    }
    in_stroke.resize(n);
  }
  InverseBatchView view() noexcept {
    InverseBatchView v{status, alpha, beta, z, {}, {}, in_stroke};
    for (int i = 0; i < kRodCount; ++i) {
      v.rods[i] = rods[i];
      v.commanded[i] = commanded[i];
    }
    return v;
  }
};

namespace detail {

/// True when `a` is empty (not wanted) or holds at least n elements.
template <class T>
bool fits(std::span<T> a, std::size_t n) noexcept {
  return a.empty() || a.size() >= n;
}

/// Validates a view for n points.
inline bool view_fits(const InverseBatchView& v, std::size_t n) noexcept {
  bool ok = v.status.size() >= n && fits(v.alpha, n) && fits(v.beta, n) && fits(v.z, n) && fits(v.in_stroke, n);
  for (int i = 0; i < kRodCount; ++i) ok = ok && fits(v.rods[i], n) && fits(v.commanded[i], n);
  return ok;
}

/// Writes lanes [0, n) of x into a (when wanted) from element `at`.
template <class Arch>
void put(std::span<double> a, std::size_t at, std::size_t n, const simd::Batch<Arch>& x) noexcept {
  if (a.empty()) return;
  if (n == simd::Batch<Arch>::size)
    x.store_unaligned(a.data() + at);
  else
    simd::store_partial(x, a.data() + at, n);
}

/// The per-lane state of the inverse kinematics of one batch of points, for the kernels above
/// it (the sensitivity's batch kernel continues from here).
template <class Arch>
struct InverseLanes {
  using B = simd::Batch<Arch>;
  using M = simd::Mask<Arch>;
  PoseTrig<B> trig{B(0.0), B(1.0), B(0.0), B(1.0)};
  B z = B(0.0), alpha = B(0.0), beta = B(0.0);
  Eigen::Matrix<B, 3, 1> rods, commanded;
  M invalid = M(false), unreachable = M(false), singular = M(false);  ///< the failures, by the scalar path's order
  M behind = M(false);  ///< behind_base: the platform flipped through the base
  std::array<M, kRodCount> in_stroke{M(false), M(false), M(false)};
  /// Lanes with a pose whose joints are all within the geometry's limits (true where open).
  M within_joint_limits = M(true);
  /// Lanes with a pose (`ok`, `out_of_stroke` or `joint_limit`).
  M posed() const noexcept { return !(invalid || unreachable || singular || behind); }
};

/// The inverse kinematics of up to Batch::size points (lanes beyond `n` are padding): exactly the
/// operations of `inverse_kinematics`, each lane's branch a mask. `geometry` is the nominal
/// machine cast to the batch (`geometry_cast`), `calibrated` whether it has a rod calibration;
/// the angles alpha, beta (two atan2, a third of the work) only with `angles` (else zero).
template <class Arch>
InverseLanes<Arch> inverse_lanes(const Geometry<simd::Batch<Arch>>& geometry, bool geometry_finite, bool calibrated,
                                 const Eigen::Matrix<simd::Batch<Arch>, 3, 1>& Q_fixed, bool angles = true) noexcept {
  using B = simd::Batch<Arch>;
  using M = simd::Mask<Arch>;
  InverseLanes<Arch> out;
  const Eigen::Matrix<B, 3, 1>& q = geometry.tool;
  const M finite_in = simd::finite(Q_fixed[0]) && simd::finite(Q_fixed[1]) && simd::finite(Q_fixed[2]);
  out.invalid = !finite_in || M(!geometry_finite);
  const Eigen::Matrix<B, 3, 1> Q = Q_fixed - geometry.central_joint;
  const InverseSquares<B> sq = inverse_squares(q, Q);
  // |Q|^2 beyond the double range: out of reach, as in the scalar path.
  out.unreachable = !out.invalid && (sq.w2 < B(0.0) || sq.v2 < B(0.0) || !simd::finite(sq.norm2));
  const B tiny = B(1e-24) * sq.norm2;
  out.singular = !out.invalid && !out.unreachable && (!(sq.norm2 > B(0.0)) || !(sq.h2 > tiny) || !(sq.d2 > tiny));
  inverse_trig(q, Q, sq, out.trig, out.z);
  out.behind = !out.invalid && !out.unreachable && !out.singular && !(out.trig.cos_alpha > B(0.0) && out.trig.cos_beta > B(0.0));
  if (angles) {
    out.alpha = xsimd::atan2(out.trig.sin_alpha, out.trig.cos_alpha);
    out.beta = xsimd::atan2(out.trig.sin_beta, out.trig.cos_beta);
  }
  out.rods = rod_lengths(geometry, out.trig, out.z);
  // Overflow of huge inputs ends as invalid_input with zero results, as in the scalar path.
  const M overflow = !(simd::finite(out.rods[0]) && simd::finite(out.rods[1]) && simd::finite(out.rods[2]) && simd::finite(out.z));
  out.invalid = out.invalid || (overflow && out.posed());
  out.commanded = calibrated ? commanded_of_joint_lengths(geometry, out.rods) : out.rods;
  for (int i = 0; i < kRodCount; ++i)
    out.in_stroke[i] = !(out.rods[i] < geometry.stroke_min) && !(out.rods[i] > geometry.stroke_max);
  // The joints' tilts against their limits, by cosines (`joint_cosines`: u_i . e3 >= cos(limit) A_i
  // and so on), only for a machine that states limits.
  if (geometry.joint_limits.any()) {
    const JointLimits& lim = geometry.joint_limits;
    const Eigen::Matrix<B, 3, 3> R = rotation_fixed_platform(out.trig);
    M within(true);
    for (int i = 0; i < kRodCount; ++i) {
      Eigen::Matrix<B, 3, 1> v = geometry.platform_joints[i];
      v[2] += out.z;
      const Eigen::Matrix<B, 3, 1> u = R * v + geometry.central_joint - geometry.base_joints[i];
      if (lim.custom_axes) {
        const Eigen::Vector3d& a = lim.base_axis[static_cast<std::size_t>(i)];
        const Eigen::Vector3d& p = lim.platform_axis[static_cast<std::size_t>(i)];
        const Eigen::Matrix<B, 3, 1> Rp = R * Eigen::Matrix<B, 3, 1>(B(p[0]), B(p[1]), B(p[2]));
        within = within && !(u[0] * B(a[0]) + u[1] * B(a[1]) + u[2] * B(a[2]) < B(lim.cos_max_tilt[0]) * out.rods[i]) &&
                 !(u[0] * Rp[0] + u[1] * Rp[1] + u[2] * Rp[2] < B(lim.cos_max_tilt[1]) * out.rods[i]);
      } else {
        within = within && !(u[2] < B(lim.cos_max_tilt[0]) * out.rods[i]) &&
                 !(u[0] * R(0, 2) + u[1] * R(1, 2) + u[2] * R(2, 2) < B(lim.cos_max_tilt[1]) * out.rods[i]);
      }
    }
    const Eigen::Vector3d& ac = lim.central_axis;
    const B central = lim.custom_axes ? R(0, 2) * B(ac[0]) + R(1, 2) * B(ac[1]) + R(2, 2) * B(ac[2]) : R(2, 2);
    out.within_joint_limits = within && !(central < B(lim.cos_max_tilt[2]));
  }
  // A failed lane's results are zero (its trig the identity's), never the garbage it computed.
  const M posed = out.posed();
  const B zero(0.0), one(1.0);
  out.trig.sin_alpha = xsimd::select(posed, out.trig.sin_alpha, zero);
  out.trig.cos_alpha = xsimd::select(posed, out.trig.cos_alpha, one);
  out.trig.sin_beta = xsimd::select(posed, out.trig.sin_beta, zero);
  out.trig.cos_beta = xsimd::select(posed, out.trig.cos_beta, one);
  out.z = xsimd::select(posed, out.z, zero);
  out.alpha = xsimd::select(posed, out.alpha, zero);
  out.beta = xsimd::select(posed, out.beta, zero);
  for (int i = 0; i < kRodCount; ++i) {
    out.rods[i] = xsimd::select(posed, out.rods[i], zero);
    out.commanded[i] = xsimd::select(posed, out.commanded[i], zero);
    out.in_stroke[i] = out.in_stroke[i] && posed;
  }
  return out;
}

/// A status as a lane's code, static_cast<int>(Status), in every lane.
template <class Arch>
simd::Batch<Arch> status_code(Status s) noexcept {
  return simd::Batch<Arch>(static_cast<double>(static_cast<int>(s)));
}

/// The status of each lane as the scalar path gives it, as a batch of codes: the failures in its
/// order (invalid input, then unreachable, then singular, then behind the base), else ok,
/// out_of_stroke or joint_limit. Chosen by
/// selects, not by a branch a lane: a toolpath's lanes mix ok and out_of_stroke, and those
/// branches were mispredicted (8 % of the batch IK's profile).
template <class Arch>
simd::Batch<Arch> lane_status_codes(const InverseLanes<Arch>& lanes) noexcept {
  using B = simd::Batch<Arch>;
  B c = xsimd::select(lanes.in_stroke[0] && lanes.in_stroke[1] && lanes.in_stroke[2],
                      xsimd::select(lanes.within_joint_limits, status_code<Arch>(Status::ok), status_code<Arch>(Status::joint_limit)),
                      status_code<Arch>(Status::out_of_stroke));
  c = xsimd::select(lanes.behind, status_code<Arch>(Status::behind_base), c);
  c = xsimd::select(lanes.singular, status_code<Arch>(Status::singular), c);
  c = xsimd::select(lanes.unreachable, status_code<Arch>(Status::unreachable), c);
  return xsimd::select(lanes.invalid, status_code<Arch>(Status::invalid_input), c);
}

/// Writes lanes [0, n) of status codes (lane_status_codes) as statuses.
template <class Arch>
void store_statuses(const simd::Batch<Arch>& codes, Status* status, std::size_t n) noexcept {
  alignas(64) double c[simd::Batch<Arch>::size];
  codes.store_aligned(c);
  for (std::size_t k = 0; k < n; ++k) status[k] = static_cast<Status>(static_cast<int>(c[k]));
}

/// The status of each lane, as the scalar path gives it.
template <class Arch>
void lane_statuses(const InverseLanes<Arch>& lanes, Status* status, std::size_t n) noexcept {
  store_statuses<Arch>(lane_status_codes(lanes), status, n);
}

/// The in-stroke bits of each lane.
template <class Arch>
void lane_in_stroke(const InverseLanes<Arch>& lanes, std::uint8_t* bits, std::size_t n) noexcept {
  constexpr std::size_t W = simd::Batch<Arch>::size;
  bool in[kRodCount][W];
  for (int i = 0; i < kRodCount; ++i) simd::store_mask(lanes.in_stroke[i], in[i]);
  for (std::size_t k = 0; k < n; ++k)
    bits[k] = static_cast<std::uint8_t>((in[0][k] ? 1 : 0) | (in[1][k] ? 2 : 0) | (in[2][k] ? 4 : 0));
}

/// Loads points [at, at + n) of P as batches (padding lanes at a reachable dummy point, so that
/// they compute quietly).
template <class Arch>
Eigen::Matrix<simd::Batch<Arch>, 3, 1> load_points(const PointsSoA& P, std::size_t at, std::size_t n) noexcept {
  using B = simd::Batch<Arch>;
  if (n == B::size) return {B::load_unaligned(P.x.data() + at), B::load_unaligned(P.y.data() + at), B::load_unaligned(P.z.data() + at)};
  return {simd::load_partial<Arch>(P.x.data() + at, n, 0.0), simd::load_partial<Arch>(P.y.data() + at, n, 0.0),
          simd::load_partial<Arch>(P.z.data() + at, n, 1.0)};
}

/// True when every coordinate of the geometry that the inverse kinematics reads is finite.
inline bool inverse_geometry_finite(const Geometry<double>& g) noexcept {
  for (int k = 0; k < 3; ++k)
    if (!is_finite(g.tool[k]) || !is_finite(g.central_joint[k])) return false;
  return true;
}

/// The batch inverse kinematics for one architecture, points [begin, end). `finite` and
/// `calibrated` are `inverse_geometry_finite` and `has_rod_calibration` of the geometry: the
/// kernels call nothing on plain doubles that another file might also instantiate, since the
/// AVX2 kernels are compiled with other instruction-set flags (src/lib/batch_avx2.cpp).
template <class Arch>
void inverse_kinematics_lanes(const Geometry<double>& geometry, bool finite, bool calibrated, const PointsSoA& P,
                              const InverseBatchView& out, std::size_t begin, std::size_t end) noexcept {
  using B = simd::Batch<Arch>;
  const Geometry<B> g = geometry_cast<B>(geometry);
  for (std::size_t at = begin; at < end; at += B::size) {
    const std::size_t n = end - at < B::size ? end - at : B::size;
    const InverseLanes<Arch> lanes =
        inverse_lanes<Arch>(g, finite, calibrated, load_points<Arch>(P, at, n), !out.alpha.empty() || !out.beta.empty());
    lane_statuses(lanes, out.status.data() + at, n);
    put<Arch>(out.alpha, at, n, lanes.alpha);
    put<Arch>(out.beta, at, n, lanes.beta);
    put<Arch>(out.z, at, n, lanes.z);
    for (int i = 0; i < kRodCount; ++i) {
      put<Arch>(out.rods[i], at, n, lanes.rods[i]);
      put<Arch>(out.commanded[i], at, n, lanes.commanded[i]);
    }
    if (!out.in_stroke.empty()) lane_in_stroke(lanes, out.in_stroke.data() + at, n);
  }
}

/// The forward kinematics of Batch::size machines at once (lane k: machine k, its lengths, its
/// start pose): exactly the operations of `forward_kinematics`, its Newton iteration run until
/// every lane has converged or failed, a lane that has stopped frozen (so each lane's iterates and
/// result are its scalar run's, whatever its neighbours). `geometry_finite` per lane as in
/// `forward_kinematics`' checks; `scale` per lane its largest length (rods, |b_i|, |p_i|) [mm].
template <class Arch>
struct ForwardLanes {
  using B = simd::Batch<Arch>;
  using M = simd::Mask<Arch>;
  Pose<B> pose{B(0.0), B(0.0), B(0.0)};
  Eigen::Matrix<B, 3, 1> point;
  M ok = M(false);                      ///< ok or out_of_stroke (see in_stroke)
  M singular = M(false), not_converged = M(false);  ///< else invalid_input
  std::array<M, kRodCount> in_stroke{M(false), M(false), M(false)};
};

/// `singularity_lever` per lane: the farthest of the tool point and the platform joints from the
/// rotation centre, shifted by z [mm].
template <class Arch>
simd::Batch<Arch> singularity_lever_lanes(const Geometry<simd::Batch<Arch>>& geometry, const simd::Batch<Arch>& z) noexcept {
  using B = simd::Batch<Arch>;
  const auto distance = [&](const Eigen::Matrix<B, 3, 1>& v) {
    const B w = v[2] + z;
    return xsimd::sqrt(v[0] * v[0] + v[1] * v[1] + w * w);
  };
  B lever = distance(geometry.tool);
  for (int i = 0; i < kRodCount; ++i) lever = xsimd::max(lever, distance(geometry.platform_joints[i]));
  return lever;
}

/// The Hadamard ratio of `jacobian_hadamard_ratio` per lane (0 where it is not finite).
template <class Arch>
simd::Batch<Arch> hadamard_ratio_lanes(const Eigen::Matrix<simd::Batch<Arch>, 3, 3>& J_in, const simd::Batch<Arch>& lever) noexcept {
  using B = simd::Batch<Arch>;
  // The copy here, not by value at the call: there the compiler copied the 288 bytes with a
  // `rep movsq`, which waited on the stores of the matrix just written (5 % of the full model).
  Eigen::Matrix<B, 3, 3> J = J_in;
  const B s = xsimd::select(lever > B(1.0), lever, B(1.0));
  for (int r = 0; r < 3; ++r) J(r, 2) *= s;
  const B rows = J.row(0).norm() * J.row(1).norm() * J.row(2).norm();
  const B ratio = J.determinant() / rows;
  return xsimd::select(simd::finite(ratio) && rows > B(0.0), xsimd::abs(ratio), B(0.0));
}

/// Per lane, !(hadamard_ratio_lanes(J, lever) > threshold), the singularity verdict, with the
/// same verdicts and mostly without its three square roots and division: the ratio's square is
/// det^2 / (n_0 n_1 n_2) with n_r the squared norms of the scaled rows, and where that stands
/// more than 1e-6 relative from threshold^2 on either side the rounding of either form (a few
/// ulps) cannot change the verdict; where it does not, for a lane of `relevant`, or where the
/// squares could overflow or underflow (n_0 n_1 n_2 outside 1e-250 .. 1e250, det^2 not finite),
/// the ratio itself decides; so it does for a threshold that is not positive (squaring it would
/// turn its sign).
template <class Arch>
simd::Mask<Arch> hadamard_singular_lanes(const Eigen::Matrix<simd::Batch<Arch>, 3, 3>& J_in, const simd::Batch<Arch>& lever,
                                         double threshold, const simd::Mask<Arch>& relevant) noexcept {
  using B = simd::Batch<Arch>;
  if (!(threshold > 0.0)) return !(hadamard_ratio_lanes<Arch>(J_in, lever) > B(threshold));
  Eigen::Matrix<B, 3, 3> J = J_in;
  const B s = xsimd::select(lever > B(1.0), lever, B(1.0));
  for (int r = 0; r < 3; ++r) J(r, 2) *= s;
  const B rows2 = J.row(0).squaredNorm() * J.row(1).squaredNorm() * J.row(2).squaredNorm();
  const B det = J.determinant(), det2 = det * det;
  const double t2 = threshold * threshold;
  const simd::Mask<Arch> scaled = rows2 >= B(1e-250) && rows2 <= B(1e250) && simd::finite(det2);
  const simd::Mask<Arch> regular = scaled && det2 > B(t2 * (1.0 + 1e-6)) * rows2;
  const simd::Mask<Arch> singular = scaled && det2 < B(t2 * (1.0 - 1e-6)) * rows2;
  if (xsimd::all(regular || singular || !relevant)) return singular;
  return !(hadamard_ratio_lanes<Arch>(J_in, lever) > B(threshold));
}

template <class Arch>
ForwardLanes<Arch> forward_lanes(const Geometry<simd::Batch<Arch>>& geometry, const Eigen::Matrix<simd::Batch<Arch>, 3, 1>& lengths,
                                 const Pose<simd::Batch<Arch>>& start, const simd::Mask<Arch>& valid,
                                 const simd::Batch<Arch>& scale, const ForwardOptions& options = {}) noexcept {
  using B = simd::Batch<Arch>;
  using M = simd::Mask<Arch>;
  ForwardLanes<Arch> out;
  const B zero(0.0), one(1.0);
  const B tolerance = xsimd::max(B(options.tolerance_mm), B(4.0 * std::numeric_limits<double>::epsilon()) * scale);
  Pose<B> pose = start;
  M active = valid, converged(false), failed(false);
  B previous(std::numeric_limits<double>::infinity());  // the last step, for the rounding floor (forward_kinematics')
  Eigen::Matrix<B, 3, 1> f;
  Eigen::Matrix<B, 3, 3> J;
  for (int it = 1; it <= options.max_iterations && xsimd::any(active); ++it) {
    rod_equations(geometry, pose, lengths, f, J);
    const B lever = singularity_lever_lanes<Arch>(geometry, pose.z);
    const M sing = active && hadamard_singular_lanes<Arch>(J, lever, options.singular_ratio, active);
    out.singular = out.singular || sing;
    active = active && !sing;
    Eigen::Matrix<B, 3, 1> step = -(J.inverse() * f);
    const B shrink = xsimd::max(xsimd::max(one, xsimd::abs(step[0]) / B(0.5)),
                                xsimd::max(xsimd::abs(step[1]) / B(0.5), xsimd::abs(step[2]) / (B(0.5) * scale)));
    const M shrunk = shrink > one;
    for (int k = 0; k < 3; ++k) step[k] = xsimd::select(shrunk, step[k] / shrink, step[k]);
    pose.alpha = xsimd::select(active, pose.alpha + step[0], pose.alpha);
    pose.beta = xsimd::select(active, pose.beta + step[1], pose.beta);
    pose.z = xsimd::select(active, pose.z + step[2], pose.z);
    const B last = xsimd::abs(step[2]) + lever * (xsimd::abs(step[0]) + xsimd::abs(step[1]));
    const M bad = active && !simd::finite(last);
    failed = failed || bad;
    active = active && !bad;
    const M stalled = last <= B(1e3) * tolerance && last >= B(0.5) * previous;
    previous = xsimd::select(active, last, previous);
    const M done = active && !shrunk && (last <= tolerance || stalled);
    converged = converged || done;
    active = active && !done;
  }
  out.not_converged = valid && !converged && !out.singular && !failed;
  // Wrap the angles into (-pi, pi] and check the branch of the inverse kinematics (K = S = 1).
  const B two_pi(2.0 * std::numbers::pi);
  const B a = pose.alpha - two_pi * xsimd::nearbyint(pose.alpha / two_pi);
  const B b = pose.beta - two_pi * xsimd::nearbyint(pose.beta / two_pi);
  pose.alpha = pose.alpha + (a - pose.alpha);
  pose.beta = pose.beta + (b - pose.beta);
  const B half_pi(0.5 * std::numbers::pi);
  const M branch = xsimd::abs(a) < half_pi && xsimd::abs(b) < half_pi && pose.z + geometry.tool[2] > zero;
  out.not_converged = out.not_converged || (converged && !branch);
  M good = converged && branch;
  Eigen::Matrix<B, 3, 1> v = geometry.tool;
  v[2] += pose.z;
  out.point = rotation_fixed_platform(trig_of(pose)) * v + geometry.central_joint;
  good = good && simd::finite(out.point[0]) && simd::finite(out.point[1]) && simd::finite(out.point[2]);
  out.ok = good;
  out.pose = pose;
  for (int i = 0; i < kRodCount; ++i)
    out.in_stroke[i] = good && !(lengths[i] < geometry.stroke_min) && !(lengths[i] > geometry.stroke_max);
  for (int k = 0; k < 3; ++k) out.point[k] = xsimd::select(good, out.point[k], zero);
  return out;
}

}  // namespace detail

/// Where `forward_kinematics_batch` writes machine k's results (element k; empty: not wanted;
/// `status` required).
struct ForwardBatchView {
  std::span<Status> status;
  std::array<std::span<double>, 3> point;  ///< end point Q [mm], fixed frame
  std::span<double> alpha, beta, z;        ///< the pose [rad, rad, mm]
};

namespace detail {

/// The machines of a forward batch as structure of arrays: field f of machine k at
/// soa[f * machine_stride(n) + k] (the kernels load lanes of one field at a time).
enum MachineField : int {
  kBase = 0,        // 9: b_i, i * 3 + coordinate
  kPlatform = 9,    // 9: p_i
  kTool = 18,       // 3
  kCentral = 21,    // 3
  kStrokeMin = 24,
  kStrokeMax = 25,
  kLengths = 26,    // 3: joint-to-joint lengths [mm]
  kValid = 29,      // 1.0 when forward_kinematics' input checks pass
  kScale = 30,      // the largest length (rods, |b_i|, |p_i|) [mm]
  kMachineFields = 31
};

/// The distance between two fields of n packed machines: n rounded up to 4, plus 4, so that the
/// 31 fields of a block of 256 machines are not 2 KB apart (which aliases in the L1 cache's sets).
inline std::size_t machine_stride(std::size_t n) noexcept { return ((n + 3) / 4) * 4 + 4; }

/// Packs n machines (one, or one per length triple) and their lengths (`forward_kinematics`'
/// input checks and tolerance scale included).
inline void pack_machines(std::span<const Geometry<double>> machines, std::span<const Eigen::Vector3d> lengths,
                          const Pose<double>& start, std::vector<double>& soa) {
  const std::size_t n = lengths.size();
  const std::size_t stride = machine_stride(n);
  soa.resize(static_cast<std::size_t>(kMachineFields) * stride);
  const bool start_finite = is_finite(start.alpha) && is_finite(start.beta) && is_finite(start.z);
  for (std::size_t k = 0; k < n; ++k) {
    const Geometry<double>& g = machines.size() == 1 ? machines[0] : machines[k];
    double* const machine = soa.data() + k;
    const auto at = [machine, stride](int f) -> double& { return machine[static_cast<std::size_t>(f) * stride]; };
    bool valid = start_finite;
    double scale = 0.0;
    for (int i = 0; i < kRodCount; ++i) {
      const double L = lengths[k][i];
      valid = valid && is_finite(L) && L > 0.0;
      scale = std::max(scale, L);
      for (int c = 0; c < 3; ++c) {
        at(kBase + i * 3 + c) = g.base_joints[i][c];
        at(kPlatform + i * 3 + c) = g.platform_joints[i][c];
        valid = valid && is_finite(g.base_joints[i][c]) && is_finite(g.platform_joints[i][c]) && is_finite(g.central_joint[c]);
      }
      // max(|b_i|, |p_i|) as the square root of the larger square: the same value, one sqrt.
      scale = std::max(scale, std::sqrt(std::max(g.base_joints[i].squaredNorm(), g.platform_joints[i].squaredNorm())));
      at(kLengths + i) = L;
    }
    for (int c = 0; c < 3; ++c) {
      at(kTool + c) = g.tool[c];
      at(kCentral + c) = g.central_joint[c];
    }
    at(kStrokeMin) = g.stroke_min;
    at(kStrokeMax) = g.stroke_max;
    at(kValid) = valid ? 1.0 : 0.0;
    at(kScale) = valid ? scale : 1.0;
    if (!valid)  // an invalid lane computes quietly on a harmless machine: the first valid one's or zeros
      for (int i = 0; i < kRodCount; ++i) at(kLengths + i) = 1.0;
  }
}

/// The batch forward kinematics for one architecture, machines [begin, end) of a packed set of n.
template <class Arch>
void forward_machines_lanes(const double* soa, std::size_t n, const Pose<double>& start, const ForwardBatchView& out,
                            const ForwardOptions& options, std::size_t begin, std::size_t end) noexcept {
  using B = simd::Batch<Arch>;
  using M = simd::Mask<Arch>;
  constexpr std::size_t W = B::size;
  for (std::size_t at = begin; at < end; at += W) {
    const std::size_t m = end - at < W ? end - at : W;
    const auto field = [&](int f) {
      const double* p = soa + static_cast<std::size_t>(f) * machine_stride(n) + at;
      return m == W ? B::load_unaligned(p) : simd::load_partial<Arch>(p, m, f >= kLengths && f < kValid ? 1.0 : 0.0);
    };
    Geometry<B> g;
    for (int i = 0; i < kRodCount; ++i)
      for (int c = 0; c < 3; ++c) {
        g.base_joints[i][c] = field(kBase + i * 3 + c);
        g.platform_joints[i][c] = field(kPlatform + i * 3 + c);
      }
    for (int c = 0; c < 3; ++c) {
      g.tool[c] = field(kTool + c);
      g.central_joint[c] = field(kCentral + c);
    }
    g.stroke_min = field(kStrokeMin);
    g.stroke_max = field(kStrokeMax);
    const Eigen::Matrix<B, 3, 1> lengths(field(kLengths), field(kLengths + 1), field(kLengths + 2));
    const M valid = field(kValid) > B(0.5);
    const Pose<B> start_b{B(start.alpha), B(start.beta), B(start.z)};
    const ForwardLanes<Arch> r = forward_lanes<Arch>(g, lengths, start_b, valid, field(kScale), options);
    bool ok[W], sing[W], nc[W], in[kRodCount][W];
    simd::store_mask(r.ok, ok);
    simd::store_mask(r.singular, sing);
    simd::store_mask(r.not_converged, nc);
    for (int i = 0; i < kRodCount; ++i) simd::store_mask(r.in_stroke[i], in[i]);
    for (std::size_t k = 0; k < m; ++k)
      out.status[at + k] = ok[k]     ? ((in[0][k] && in[1][k] && in[2][k]) ? Status::ok : Status::out_of_stroke)
                           : sing[k] ? Status::singular
                           : nc[k]   ? Status::not_converged
                                     : Status::invalid_input;
    const B zero(0.0);
    for (int c = 0; c < 3; ++c) put<Arch>(out.point[c], at, m, r.point[c]);
    put<Arch>(out.alpha, at, m, xsimd::select(r.ok, r.pose.alpha, zero));
    put<Arch>(out.beta, at, m, xsimd::select(r.ok, r.pose.beta, zero));
    put<Arch>(out.z, at, m, xsimd::select(r.ok, r.pose.z, zero));
  }
}

}  // namespace detail
}  // namespace tricept
