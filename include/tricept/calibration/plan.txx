#pragma once
/// \file
/// Definitions of `tricept/calibration/plan.hpp` (header-only mode includes them; compiled mode
/// builds them once into `tricept::compiled`).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Dense>

#include "tricept/autodiff/full_sensitivity_at_pose.hpp"
#include "tricept/calibration/calibrate.hpp"
#include "tricept/calibration/plan.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/uncertainty/random.hpp"

namespace tricept {

namespace detail {

/// The criterion of an information matrix M (L x L) of m poses, as a score to maximise.
inline double plan_score(const Eigen::MatrixXd& M, int m, const PlanOptions& o, const std::vector<Eigen::MatrixXd>& grid_A) {
  const Eigen::Index L = M.rows();
  if (o.criterion == PlanCriterion::D) {
    const Eigen::LLT<Eigen::MatrixXd> llt(M);
    if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
    return 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum() / static_cast<double>(L);
  }
  if (o.criterion == PlanCriterion::A || o.criterion == PlanCriterion::G) {
    const Eigen::LLT<Eigen::MatrixXd> llt(M);
    if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
    const Eigen::MatrixXd Minv = llt.solve(Eigen::MatrixXd::Identity(L, L));
    if (o.criterion == PlanCriterion::A) return -Minv.trace();
    double worst = 0.0;
    for (const Eigen::MatrixXd& A : grid_A) {
      const Eigen::Matrix3d U = A * Minv * A.transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(U, Eigen::EigenvaluesOnly);
      worst = std::max(worst, std::sqrt(std::max(eig.eigenvalues()[2], 0.0)));
    }
    return -worst;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd lambda = eig.eigenvalues().cwiseMax(0.0);
  const double lmin = lambda[0], lmax = lambda[L - 1];
  const double smin = std::sqrt(lmin), smax = std::sqrt(lmax);
  switch (o.criterion) {
    case PlanCriterion::E: return lmin;
    case PlanCriterion::O1:
      if (!(lmin > 0.0)) return 0.0;
      return std::exp(0.5 * lambda.array().log().mean()) / std::sqrt(static_cast<double>(m));
    case PlanCriterion::O2: return smax > 0.0 ? smin / smax : 0.0;
    case PlanCriterion::O3: return smin;
    case PlanCriterion::O4: return smax > 0.0 ? lmin / smax : 0.0;
    default: return 0.0;
  }
}

/// The deviations' information after the registration (the last `R` rows and columns) is
/// eliminated: the Schur complement; a zero matrix when the registration is not determined.
inline Eigen::MatrixXd reduced_information(const Eigen::MatrixXd& M, int R) {
  if (R == 0) return M;
  const Eigen::Index L = M.rows() - R;
  const Eigen::LLT<Eigen::MatrixXd> llt(M.bottomRightCorner(R, R));
  if (llt.info() != Eigen::Success) return Eigen::MatrixXd::Zero(L, L);
  const Eigen::MatrixXd S = M.topLeftCorner(L, L) - M.topRightCorner(L, R) * llt.solve(M.bottomLeftCorner(R, L));
  return 0.5 * (S + S.transpose());
}

/// The criterion as reported: A and G as the values they minimise.
inline double plan_reported(double score, PlanCriterion c) {
  return c == PlanCriterion::A || c == PlanCriterion::G ? -score : score;
}

/// Why `plan_measurements` cannot choose (an empty text when it can): no parameters, more poses
/// than candidates, fewer residuals than unknowns, G without a grid.
inline std::string plan_refusal(int M, int N, int L, const PlanOptions& o) {
  if (L == 0 || static_cast<int>(o.scales.size()) != L) return "no parameters to plan for";
  if (N < 1 || N > M) return "cannot choose " + std::to_string(N) + " poses from " + std::to_string(M) + " candidates";
  const int unknowns = L + (o.instrument ? 6 : 0);
  if (3 * N < unknowns)
    return std::to_string(N) + " poses give " + std::to_string(3 * N) + " residuals for " + std::to_string(unknowns) +
           (o.instrument ? " parameters (the registration's 6 included)" : " parameters") + ": choose at least " +
           std::to_string((unknowns + 2) / 3);
  if (o.criterion == PlanCriterion::G && o.grid.empty()) return "criterion G needs a grid of points (a cube)";
  return {};
}

/// The scaled Jacobian of each candidate into `J` (3 x L, and the registration's 3 x 6 after them
/// in the instrument frame: y = R(w) (Q - centroid) + t' at w = 0, dy/dw = -[Q - centroid]x).
/// Returns an empty text, or why a candidate has none.
inline std::string candidate_jacobians(const Geometry<double>& nominal, const std::vector<Eigen::Vector3d>& candidates,
                                       const PlanOptions& o, std::vector<Eigen::MatrixXd>& J) {
  const int M = static_cast<int>(candidates.size()), L = static_cast<int>(o.parameters.size()), R = o.instrument ? 6 : 0;
  J.assign(static_cast<std::size_t>(M), Eigen::MatrixXd());
  std::vector<Eigen::Vector3d> Q_nominal(static_cast<std::size_t>(M));
  const ParameterVector<double> zero = ParameterVector<double>::Zero();
  for (int c = 0; c < M; ++c) {
    const ForwardResult<double> fk = forward_kinematics_commanded(nominal, candidates[static_cast<std::size_t>(c)]);
    PredictedPoint p;
    if (has_pose(fk.status))
      p = predict_tool_point(nominal, zero, candidates[static_cast<std::size_t>(c)], fk.pose);
    if (p.status != Status::ok) return "candidate " + std::to_string(c + 1) + ": no forward solution or a singular pose";
    Eigen::MatrixXd Jc = Eigen::MatrixXd::Zero(3, L + R);
    for (int j = 0; j < L; ++j)
      Jc.col(j) = p.J_Q_theta.col(o.parameters[static_cast<std::size_t>(j)]) * (o.scales[static_cast<std::size_t>(j)] / o.sigma_mm);
    J[static_cast<std::size_t>(c)] = Jc;
    Q_nominal[static_cast<std::size_t>(c)] = p.point;
  }
  if (o.instrument) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& q : Q_nominal) centroid += q;
    centroid /= static_cast<double>(M);
    for (int c = 0; c < M; ++c)
      J[static_cast<std::size_t>(c)].rightCols(6) = registration_jacobian_at_identity(Q_nominal[static_cast<std::size_t>(c)] - centroid) / o.sigma_mm;
  }
  return {};
}

/// G: dQ/dx at the grid points with a pose (mm per scaled unit).
inline std::vector<Eigen::MatrixXd> grid_sensitivities(const Geometry<double>& nominal, const PlanOptions& o) {
  const int L = static_cast<int>(o.parameters.size());
  std::vector<Eigen::MatrixXd> grid_A;
  for (const Eigen::Vector3d& Q : o.grid) {
    const InverseResult<double> ik = inverse_kinematics(nominal, Q);
    if (!has_pose(ik.status)) continue;
    Eigen::Matrix<double, 3, kParameterCount> JQ;
    if (full_sensitivity_at_pose(nominal, ik.trig, ik.pose.z, ik.rods, JQ) != Status::ok) continue;
    Eigen::MatrixXd A(3, L);
    for (int j = 0; j < L; ++j) A.col(j) = JQ.col(o.parameters[static_cast<std::size_t>(j)]) * o.scales[static_cast<std::size_t>(j)];
    grid_A.push_back(A);
  }
  return grid_A;
}

/// The greedy D-optimal start: N candidates, each step the one of the largest
/// log det(I + J M^-1 J^T), from M = eps I (a ridge that only breaks ties while M is singular);
/// `in` marks them.
inline std::vector<int> greedy_plan(const std::vector<Eigen::MatrixXd>& J, int N, std::vector<char>& in) {
  const int M = static_cast<int>(J.size());
  const Eigen::Index P = J.empty() ? 0 : J[0].cols();
  std::vector<int> chosen;
  Eigen::MatrixXd Minfo = 1e-9 * Eigen::MatrixXd::Identity(P, P);
  for (int step = 0; step < N; ++step) {
    const Eigen::MatrixXd Minv = Minfo.llt().solve(Eigen::MatrixXd::Identity(P, P));
    double best = -std::numeric_limits<double>::infinity();
    int arg = -1;
    for (int c = 0; c < M; ++c) {
      if (in[static_cast<std::size_t>(c)]) continue;
      const Eigen::MatrixXd& Jc = J[static_cast<std::size_t>(c)];
      const Eigen::Matrix3d S = Eigen::Matrix3d::Identity() + Jc * Minv * Jc.transpose();
      const double gain = std::log(S.determinant());
      if (gain > best) {
        best = gain;
        arg = c;
      }
    }
    in[static_cast<std::size_t>(arg)] = 1;
    chosen.push_back(arg);
    Minfo.noalias() += J[static_cast<std::size_t>(arg)].transpose() * J[static_cast<std::size_t>(arg)];
  }
  return chosen;
}

}  // namespace detail

TRICEPT_INLINE PlanResult plan_measurements(const Geometry<double>& nominal, const std::vector<Eigen::Vector3d>& candidates,
                                            const PlanOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult out;
  const int M = static_cast<int>(candidates.size()), N = o.poses, L = static_cast<int>(o.parameters.size());
  out.message = detail::plan_refusal(M, N, L, o);
  if (!out.message.empty()) return out;
  const int R = o.instrument ? 6 : 0;
  std::vector<Eigen::MatrixXd> J;
  out.message = detail::candidate_jacobians(nominal, candidates, o, J);
  if (!out.message.empty()) return out;
  const std::vector<Eigen::MatrixXd> grid_A = o.criterion == PlanCriterion::G ? detail::grid_sensitivities(nominal, o)
                                                                              : std::vector<Eigen::MatrixXd>();
  // Every criterion is of the deviations' information, the registration eliminated.
  const auto score_of = [&](const Eigen::MatrixXd& Mfull, int m) {
    return detail::plan_score(detail::reduced_information(Mfull, R), m, o, grid_A);
  };
  const auto information = [&](const std::vector<int>& set) {
    Eigen::MatrixXd I = Eigen::MatrixXd::Zero(L + R, L + R);
    for (int c : set) I.noalias() += J[static_cast<std::size_t>(c)].transpose() * J[static_cast<std::size_t>(c)];
    return I;
  };
  std::vector<char> in(static_cast<std::size_t>(M), 0);
  std::vector<int> chosen = detail::greedy_plan(J, N, in);
  // DETMAX exchanges on the criterion asked for.
  double score = score_of(information(chosen), N);
  for (int ex = 0; ex < o.max_exchanges; ++ex) {
    const Eigen::MatrixXd base = information(chosen);
    double best_add = -std::numeric_limits<double>::infinity();
    int add = -1;
    for (int c = 0; c < M; ++c) {
      if (in[static_cast<std::size_t>(c)]) continue;
      const Eigen::MatrixXd Mc = base + J[static_cast<std::size_t>(c)].transpose() * J[static_cast<std::size_t>(c)];
      const double s = score_of(Mc, N + 1);
      if (s > best_add) {
        best_add = s;
        add = c;
      }
    }
    if (add < 0) break;
    const Eigen::MatrixXd plus = base + J[static_cast<std::size_t>(add)].transpose() * J[static_cast<std::size_t>(add)];
    double best_drop = -std::numeric_limits<double>::infinity();
    int drop = -1;
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      const Eigen::MatrixXd& Ji = J[static_cast<std::size_t>(chosen[i])];
      const double s = score_of(plus - Ji.transpose() * Ji, N);
      if (s > best_drop) {
        best_drop = s;
        drop = static_cast<int>(i);
      }
    }
    // Dropping the pose just added gives the old score back: no strict gain ends the search.
    if (drop < 0 || !(best_drop > score + 1e-12 * std::abs(score))) break;
    in[static_cast<std::size_t>(chosen[static_cast<std::size_t>(drop)])] = 0;
    chosen[static_cast<std::size_t>(drop)] = add;
    in[static_cast<std::size_t>(add)] = 1;
    score = best_drop;
    ++out.exchanges;
  }
  std::sort(chosen.begin(), chosen.end());
  out.chosen = chosen;
  out.criterion = detail::plan_reported(score, o.criterion);
  // Random plans of the same size, for comparison.
  for (int r = 0; r < o.random_plans; ++r) {
    TrialRng rng(o.seed ^ 0x9A11D0ULL, static_cast<std::uint64_t>(r));
    std::vector<int> idx(static_cast<std::size_t>(M));
    std::iota(idx.begin(), idx.end(), 0);
    for (int i = 0; i < N; ++i) {  // partial Fisher-Yates
      const int j = i + static_cast<int>(rng.uniform() * (M - i));
      std::swap(idx[static_cast<std::size_t>(i)], idx[static_cast<std::size_t>(std::min(j, M - 1))]);
    }
    idx.resize(static_cast<std::size_t>(N));
    out.random_criteria.push_back(detail::plan_reported(score_of(information(idx), N), o.criterion));
  }
  out.ok = true;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace tricept
