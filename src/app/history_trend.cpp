// The statistics of a machine's history: change tests, drift rates, the next calibration's date
// (docs/history.md, "The tests").
#include "app/history_trend.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <boost/math/special_functions/gamma.hpp>

#include "app/model.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "tricept/kinematics/inverse.hpp"

namespace tricept::app {
namespace {

constexpr double kDaysPerYear = 365.25;

/// Days from 1970-01-01 to y-m-d (H. Hinnant's days_from_civil).
long long days_from_civil(long long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

/// The chi-square distribution's upper tail.
double chi2_tail(double chi2, int dof) {
  if (dof <= 0) return 1.0;
  return boost::math::gamma_q(0.5 * dof, 0.5 * std::max(chi2, 0.0));
}

/// x^T C^+ x and rank(C), C symmetric positive semi-definite (eigenvalues below 1e-10 of the
/// largest dropped).
std::pair<double, int> pseudo_quadratic(const Eigen::MatrixXd& C, const Eigen::VectorXd& x) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C);
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double top = ev.size() ? ev.maxCoeff() : 0.0;
  double q = 0.0;
  int rank = 0;
  for (Eigen::Index k = 0; k < ev.size(); ++k) {
    if (!(ev[k] > 1e-10 * top)) continue;
    const double c = es.eigenvectors().col(k).dot(x);
    q += c * c / ev[k];
    ++rank;
  }
  return {q, rank};
}

Eigen::Index index_of(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<Eigen::Index>(it - names.begin());
}

/// Calibrations of different deviations compared on common ground: the deviations identified in
/// all of them (I, in the first one's order), and those any of them considered (C) with their
/// prior P (an entry from a calibration that considered both deviations; zero where none did).
struct CommonGround {
  std::vector<std::string> I, C;
  Eigen::MatrixXd P;
};

CommonGround common_ground(const std::vector<const CalibrationEntry*>& es) {
  CommonGround g;
  for (const std::string& n : es.front()->identified) {
    bool everywhere = true;
    for (const CalibrationEntry* e : es) everywhere = everywhere && index_of(e->identified, n) >= 0;
    if (everywhere) g.I.push_back(n);
  }
  for (const CalibrationEntry* e : es)
    for (const std::string& n : e->considered)
      if (index_of(g.C, n) < 0) g.C.push_back(n);
  const Eigen::Index q = static_cast<Eigen::Index>(g.C.size());
  g.P = Eigen::MatrixXd::Zero(q, q);
  Eigen::MatrixXi set = Eigen::MatrixXi::Zero(q, q);
  const std::vector<std::string>* previous = nullptr;
  for (const CalibrationEntry* e : es) {
    if (previous && *previous == e->considered) continue;  // the same deviations: their entries are set
    previous = &e->considered;
    const std::size_t qe = e->considered.size();
    std::vector<Eigen::Index> at(qe);
    for (std::size_t a = 0; a < qe; ++a) at[a] = index_of(g.C, e->considered[a]);
    const Eigen::MatrixXd Pe = e->prior();
    for (std::size_t a = 0; a < qe; ++a)
      for (std::size_t b = 0; b < qe; ++b) {
        if (!set(at[a], at[b])) g.P(at[a], at[b]) = Pe(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
        set(at[a], at[b]) = 1;
      }
  }
  return g;
}

/// A calibration on common ground: its values and fit covariance over I, and K over (I, C)
/// (zero columns for what it identified or did not consider).
struct View {
  Eigen::VectorXd v;
  Eigen::MatrixXd F, K;
};

View view_of(const CalibrationEntry& e, const CommonGround& g) {
  const Eigen::Index p = static_cast<Eigen::Index>(g.I.size()), q = static_cast<Eigen::Index>(g.C.size());
  View w{Eigen::VectorXd(p), Eigen::MatrixXd(p, p), Eigen::MatrixXd::Zero(p, q)};
  std::vector<Eigen::Index> at, column;
  for (const std::string& n : g.I) at.push_back(index_of(e.identified, n));
  for (const std::string& n : e.considered) column.push_back(index_of(g.C, n));
  const Eigen::MatrixXd K = e.K();
  for (Eigen::Index i = 0; i < p; ++i) {
    w.v[i] = e.values[at[static_cast<std::size_t>(i)]];
    for (Eigen::Index j = 0; j < p; ++j) w.F(i, j) = e.fit_covariance(at[static_cast<std::size_t>(i)], at[static_cast<std::size_t>(j)]);
    for (std::size_t c = 0; c < column.size(); ++c) w.K(i, column[c]) = K(at[static_cast<std::size_t>(i)], static_cast<Eigen::Index>(c));
  }
  return w;
}

}  // namespace

Eigen::MatrixXd CalibrationEntry::prior() const {
  const Eigen::Index p = static_cast<Eigen::Index>(identified.size()), q = static_cast<Eigen::Index>(considered.size());
  return machine_covariance.block(p, p, q, q);
}

Eigen::MatrixXd CalibrationEntry::K() const {
  const Eigen::Index p = static_cast<Eigen::Index>(identified.size()), q = static_cast<Eigen::Index>(considered.size());
  if (q == 0) return Eigen::MatrixXd::Zero(p, 0);
  const Eigen::MatrixXd S21 = machine_covariance.block(p, 0, q, p);
  return -prior().ldlt().solve(S21).transpose();
}

double days_of_date(const std::string& date, const std::string& what) {
  const auto bad = [&](const char* why) { return UsageError(what + ": '" + date + "' " + why + " (YYYY-MM-DD or YYYY-MM-DDTHH:MM)"); };
  const bool with_time = date.size() == 16;
  if (date.size() != 10 && !with_time) throw bad("is not a date");
  for (std::size_t i = 0; i < date.size(); ++i) {
    const bool sep = i == 4 || i == 7 || i == 10 || i == 13;
    const char want = i == 10 ? 'T' : i == 13 ? ':' : '-';
    if (sep ? date[i] != want : !(date[i] >= '0' && date[i] <= '9')) throw bad("is not a date");
  }
  const int y = std::stoi(date.substr(0, 4)), m = std::stoi(date.substr(5, 2)), d = std::stoi(date.substr(8, 2));
  static constexpr int kMonthDays[12] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  if (m < 1 || m > 12 || d < 1 || d > kMonthDays[m - 1] || (m == 2 && d == 29 && !leap)) throw bad("is no such day");
  double days = static_cast<double>(days_from_civil(y, static_cast<unsigned>(m), static_cast<unsigned>(d)));
  if (with_time) {
    const int h = std::stoi(date.substr(11, 2)), mi = std::stoi(date.substr(14, 2));
    if (h > 23 || mi > 59) throw bad("is no such time");
    days += (h * 60 + mi) / 1440.0;
  }
  return days;
}

std::string date_of_days(double days) {
  // H. Hinnant's civil_from_days.
  long long z = static_cast<long long>(std::floor(days)) + 719468;
  const long long era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  const unsigned d = doy - (153 * mp + 2) / 5 + 1;
  const unsigned m = mp < 10 ? mp + 3 : mp - 9;
  const long long y = static_cast<long long>(yoe) + era * 400 + (m <= 2);
  return format("%04lld-%02u-%02u", y, m, d);
}

ChangeTest change_between(const CalibrationEntry& a, const CalibrationEntry& b, double alpha) {
  ChangeTest t;
  t.from = a.id;
  t.to = b.id;
  t.from_date = a.date;
  t.to_date = b.date;
  const CommonGround g = common_ground({&a, &b});
  if (g.I.empty()) {
    t.reason = "the two calibrations identified no deviation in common";
    return t;
  }
  const View va = view_of(a, g), vb = view_of(b, g);
  const Eigen::MatrixXd dK = va.K - vb.K;
  const Eigen::MatrixXd C = va.F + vb.F + dK * g.P * dK.transpose();
  const Eigen::VectorXd d = vb.v - va.v;
  const auto [chi2, rank] = pseudo_quadratic(0.5 * (C + C.transpose()), d);
  t.comparable = true;
  t.chi2 = chi2;
  t.dof = rank;
  t.p_value = chi2_tail(chi2, rank);
  t.significant = t.p_value < alpha;
  const double p = static_cast<double>(d.size());
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    DeviationChange c;
    c.name = g.I[static_cast<std::size_t>(i)];
    c.difference = d[i];
    c.standard_uncertainty = std::sqrt(std::max(C(i, i), 0.0));
    c.z = c.standard_uncertainty > 0.0 ? d[i] / c.standard_uncertainty : 0.0;
    c.p_value = std::erfc(std::abs(c.z) / std::sqrt(2.0));
    c.significant = c.p_value < alpha / p;
    t.deviations.push_back(c);
  }
  std::stable_sort(t.deviations.begin(), t.deviations.end(),
                   [](const DeviationChange& x, const DeviationChange& y) { return std::abs(x.z) > std::abs(y.z); });
  return t;
}

DriftFit drift_fit(const std::vector<CalibrationEntry>& all) {
  DriftFit f;
  if (all.empty()) {
    f.reason = "no calibration";
    return f;
  }
  // The deviations every calibration identified (the latest one's order).
  const CalibrationEntry& last = all.back();
  std::vector<const CalibrationEntry*> cal{&last};
  for (std::size_t i = 0; i + 1 < all.size(); ++i) cal.push_back(&all[i]);
  const CommonGround ground = common_ground(cal);
  cal.erase(cal.begin());
  cal.push_back(&last);
  bool spread = false;
  for (const CalibrationEntry* e : cal) spread = spread || e->days != last.days;
  if (cal.size() < 2 || !spread) {
    f.reason = "fewer than two calibrations on different dates";
    return f;
  }
  if (ground.I.empty()) {
    f.reason = "no deviation identified in every calibration";
    return f;
  }
  const Eigen::Index p = static_cast<Eigen::Index>(ground.I.size()), q = static_cast<Eigen::Index>(ground.C.size());
  const Eigen::MatrixXd& P = ground.P;
  // Sums over the records (W_i = F_i^-1, X_i = [I, tau_i I]).
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * p, 2 * p), B = Eigen::MatrixXd::Zero(2 * p, q), S = Eigen::MatrixXd::Zero(q, q);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(2 * p), h = Eigen::VectorXd::Zero(q);
  std::vector<Eigen::MatrixXd> W, WK;
  std::vector<Eigen::VectorXd> values;
  std::vector<double> tau;
  for (const CalibrationEntry* e : cal) {
    const double ti = (e->days - last.days) / kDaysPerYear;
    const View w = view_of(*e, ground);
    const Eigen::LDLT<Eigen::MatrixXd> F(w.F);
    if (F.info() != Eigen::Success || !F.isPositive()) {
      f.reason = "record " + std::to_string(e->id) + ": its fit covariance is not positive definite";
      return f;
    }
    const Eigen::MatrixXd Wi = F.solve(Eigen::MatrixXd::Identity(p, p));
    const Eigen::MatrixXd WKi = Wi * w.K;
    A.topLeftCorner(p, p) += Wi;
    A.topRightCorner(p, p) += ti * Wi;
    A.bottomRightCorner(p, p) += ti * ti * Wi;
    g.head(p) += Wi * w.v;
    g.tail(p) += ti * (Wi * w.v);
    B.topRows(p) += WKi;
    B.bottomRows(p) += ti * WKi;
    S += w.K.transpose() * WKi;
    h += WKi.transpose() * w.v;
    values.push_back(w.v);
    W.push_back(Wi);
    WK.push_back(WKi);
    tau.push_back(ti);
    f.records.push_back(e->id);
  }
  A.bottomLeftCorner(p, p) = A.topRightCorner(p, p).transpose();
  // (P^-1 + S)^-1 = P (I + S P)^-1: no inverse of P (a considered deviation of zero prior).
  const Eigen::MatrixXd Minv = q ? Eigen::MatrixXd(P * (Eigen::MatrixXd::Identity(q, q) + S * P).partialPivLu().inverse())
                                 : Eigen::MatrixXd::Zero(0, 0);
  const Eigen::MatrixXd N = A - B * Minv * B.transpose();
  const Eigen::LDLT<Eigen::MatrixXd> Nf(0.5 * (N + N.transpose()));
  if (Nf.info() != Eigen::Success || !Nf.isPositive()) {
    f.reason = "the drift's normal equations are singular";
    return f;
  }
  const Eigen::VectorXd beta = Nf.solve(g - B * (Minv * h));
  const Eigen::MatrixXd cov = Nf.solve(Eigen::MatrixXd::Identity(2 * p, 2 * p));
  f.computed = true;
  f.names = ground.I;
  f.last_days = last.days;
  f.current = beta.head(p);
  f.rate = beta.tail(p);
  f.rate_covariance = 0.5 * (cov.bottomRightCorner(p, p) + cov.bottomRightCorner(p, p).transpose());
  // The residuals' chi-square r^T V^-1 r = sum r_i^T W_i r_i - u^T Minv u, u = sum K_i^T W_i r_i.
  double rr = 0.0;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(q);
  for (std::size_t i = 0; i < cal.size(); ++i) {
    const Eigen::VectorXd r = values[i] - f.current - tau[i] * f.rate;
    rr += r.dot(W[i] * r);
    u += WK[i].transpose() * r;
  }
  f.chi2 = rr - (q ? u.dot(Minv * u) : 0.0);
  f.dof = static_cast<int>((static_cast<Eigen::Index>(cal.size()) - 2) * p);
  f.p_value = chi2_tail(f.chi2, f.dof);
  return f;
}

namespace {

/// The points of the latest calibration's cube, each with U_y and J (the identified columns).
struct SpecPoint {
  Eigen::Matrix3d U_y;
  Eigen::MatrixXd J;  ///< 3 x p
};

/// The largest sqrt(lambda_max(U_y + tau^2 (J b)(J b)^T + tau^2 J U J^T)) over the points [mm].
double figure_at(const std::vector<SpecPoint>& pts, const Eigen::VectorXd& b, const Eigen::MatrixXd* Ub, double tau) {
  double worst = 0.0;
  for (const SpecPoint& s : pts) {
    const Eigen::Vector3d Jb = s.J * b;
    Eigen::Matrix3d M = s.U_y + tau * tau * Jb * Jb.transpose();
    if (Ub) M += tau * tau * s.J * *Ub * s.J.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(M, Eigen::EigenvaluesOnly);
    worst = std::max(worst, std::sqrt(std::max(es.eigenvalues()[2], 0.0)));
  }
  return worst;
}

/// The first tau in (0, horizon] where the figure reaches `spec` [mm], or a negative value when
/// it does not (bisection to a minute: the figure grows with tau).
double crossing(const std::vector<SpecPoint>& pts, const Eigen::VectorXd& b, const Eigen::MatrixXd* Ub, double spec, double horizon) {
  if (figure_at(pts, b, Ub, horizon) < spec) return -1.0;
  double lo = 0.0, hi = horizon;
  while (hi - lo > 1.0 / (kDaysPerYear * 1440.0)) {
    const double mid = 0.5 * (lo + hi);
    (figure_at(pts, b, Ub, mid) >= spec ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

NextCalibration next_calibration(const Config& latest, const DriftFit& drift, double spec_um) {
  NextCalibration n;
  n.spec_um = spec_um;
  if (!drift.computed) {
    n.reason = "no drift rates: " + drift.reason;
    return n;
  }
  if (!latest.cube) {
    n.reason = "the latest calibrated config has no workspace.cube";
    return n;
  }
  const std::vector<std::string> inputs = input_names(latest);
  std::vector<int> column;
  for (const std::string& name : drift.names) {
    const auto it = std::find(inputs.begin(), inputs.end(), name);
    if (it == inputs.end()) {
      n.reason = "the latest calibrated config has no input " + name;
      return n;
    }
    column.push_back(static_cast<int>(it - inputs.begin()));
  }
  std::vector<SpecPoint> pts;
  for (const auto& [label, Q] : cube_points(*latest.cube)) {
    const InverseResult<double> ik = inverse_kinematics(latest.model.geometry, Q);
    require_status(ik.status, "history trend --spec-um: the cube's " + label, true);
    const ModelSensitivity s = model_sensitivity(latest, ik.trig, ik.pose.z, ik.rods, "history trend --spec-um: the cube's " + label);
    SpecPoint sp{s.U_y, Eigen::MatrixXd(3, static_cast<Eigen::Index>(column.size()))};
    for (std::size_t k = 0; k < column.size(); ++k) sp.J.col(static_cast<Eigen::Index>(k)) = s.A.col(column[k]);
    pts.push_back(std::move(sp));
  }
  const double spec = spec_um * 1e-3;
  n.figure_now_um = figure_at(pts, drift.rate, nullptr, 0.0) * 1e3;
  n.computed = true;
  if (n.figure_now_um >= spec_um) {
    n.outside_now = true;
    n.date = n.low = n.high = date_of_days(drift.last_days);
    return n;
  }
  // The date with the fitted rate and its uncertainty (E[d d^T] = b b^T + U_b).
  const double tau = crossing(pts, drift.rate, &drift.rate_covariance, spec, n.horizon_years);
  n.years = tau;
  if (tau > 0.0) n.date = date_of_days(drift.last_days + tau * kDaysPerYear);
  // The 95 % interval over the rate's distribution.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(drift.rate_covariance);
  const Eigen::MatrixXd L = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  std::mt19937_64 rng(20261225);
  std::normal_distribution<double> z;
  constexpr int kDraws = 2000;
  std::vector<double> t(kDraws);
  for (int k = 0; k < kDraws; ++k) {
    Eigen::VectorXd e(drift.rate.size());
    for (Eigen::Index i = 0; i < e.size(); ++i) e[i] = z(rng);
    const double c = crossing(pts, drift.rate + L * e, nullptr, spec, n.horizon_years);
    t[static_cast<std::size_t>(k)] = c > 0.0 ? c : std::numeric_limits<double>::infinity();
  }
  std::sort(t.begin(), t.end());
  const double lo = t[static_cast<std::size_t>(0.025 * kDraws)], hi = t[static_cast<std::size_t>(0.975 * kDraws) - 1];
  if (std::isfinite(lo)) n.low = date_of_days(drift.last_days + lo * kDaysPerYear);
  if (std::isfinite(hi)) n.high = date_of_days(drift.last_days + hi * kDaysPerYear);
  return n;
}

FigureCrossing figure_crossing(const std::vector<FigurePoint>& points, double spec, const std::string& figure) {
  FigureCrossing c;
  c.figure = figure;
  c.spec = spec;
  c.evaluations = static_cast<int>(points.size());
  bool spread = false;
  for (const FigurePoint& p : points) spread = spread || p.days != points.back().days;
  if (points.size() < 2 || !spread) {
    c.reason = "fewer than two evaluations on different dates";
    return c;
  }
  const double last = points.back().days;
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  double top = 0.0;
  for (const FigurePoint& p : points) top = std::max(top, p.u);
  for (const FigurePoint& p : points) {
    const double tau = (p.days - last) / kDaysPerYear;
    const double w = 1.0 / std::pow(std::max(p.u, 1e-9 * std::max(top, 1e-300)), 2);
    const Eigen::Vector2d x(1.0, tau);
    A += w * x * x.transpose();
    g += w * p.value * x;
  }
  const Eigen::LDLT<Eigen::Matrix2d> f(A);
  if (f.info() != Eigen::Success || !f.isPositive()) {
    c.reason = "the fit's normal equations are singular";
    return c;
  }
  const Eigen::Vector2d beta = f.solve(g);
  double chi2 = 0.0;
  for (const FigurePoint& p : points) {
    const double r = p.value - beta[0] - beta[1] * (p.days - last) / kDaysPerYear;
    chi2 += r * r / std::pow(std::max(p.u, 1e-9 * std::max(top, 1e-300)), 2);
  }
  const int dof = static_cast<int>(points.size()) - 2;
  c.birge = dof > 0 ? std::max(1.0, std::sqrt(chi2 / dof)) : 1.0;
  const Eigen::Matrix2d cov = c.birge * c.birge * f.solve(Eigen::Matrix2d::Identity());
  c.computed = true;
  c.current = beta[0];
  c.rate = beta[1];
  c.current_u = std::sqrt(std::max(cov(0, 0), 0.0));
  c.rate_u = std::sqrt(std::max(cov(1, 1), 0.0));
  if (c.current >= spec) {
    c.outside_now = true;
    c.date = c.low = c.high = date_of_days(last);
    return c;
  }
  const auto when = [&](double a, double b) {  // years after t_last; infinity: not within the horizon
    if (a >= spec) return 0.0;
    if (!(b > 0.0)) return std::numeric_limits<double>::infinity();
    const double t = (spec - a) / b;
    return t <= c.horizon_years ? t : std::numeric_limits<double>::infinity();
  };
  const double t = when(c.current, c.rate);
  if (std::isfinite(t)) c.date = date_of_days(last + t * kDaysPerYear);
  const Eigen::LLT<Eigen::Matrix2d> L(cov);
  std::mt19937_64 rng(20261226);
  std::normal_distribution<double> z;
  constexpr int kDraws = 2000;
  std::vector<double> ts(kDraws);
  for (int k = 0; k < kDraws; ++k) {
    const Eigen::Vector2d e(z(rng), z(rng));
    const Eigen::Vector2d d = beta + (L.info() == Eigen::Success ? Eigen::Vector2d(L.matrixL() * e) : Eigen::Vector2d::Zero());
    ts[static_cast<std::size_t>(k)] = when(d[0], d[1]);
  }
  std::sort(ts.begin(), ts.end());
  const double lo = ts[static_cast<std::size_t>(0.025 * kDraws)], hi = ts[static_cast<std::size_t>(0.975 * kDraws) - 1];
  if (std::isfinite(lo)) c.low = date_of_days(last + lo * kDaysPerYear);
  if (std::isfinite(hi)) c.high = date_of_days(last + hi * kDaysPerYear);
  return c;
}

}  // namespace tricept::app
