// tricept-unc plan: choose the poses to measure for a calibration (optimal design).
#include <algorithm>

#include "io/calibrated_config.hpp"
#include "app/plan.hpp"
#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/model.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "io/staging.hpp"
#include "tricept/calibration/calibrate.hpp"
#include "tricept/calibration/plan.hpp"
#include "tricept/calibration/simulate.hpp"
#include "tricept/kinematics/inverse.hpp"

namespace tricept::app {

namespace {

/// --criterion by the library's names (D, A, E, O1-O4, G).
PlanCriterion plan_criterion(const std::string& name) {
  for (int c = 0; c <= static_cast<int>(PlanCriterion::G); ++c)
    if (name == to_string(static_cast<PlanCriterion>(c))) return static_cast<PlanCriterion>(c);
  throw UsageError("plan: --criterion: expected D, A, E, O1, O2, O3, O4 or G, got '" + name + "'");
}

/// The deviations a plan is made for and the candidates' weighted identification Jacobians.
struct PlanDeviations {
  Eigen::MatrixXd J, Jr;                  ///< by theta, and by the registration (instrument frame)
  std::vector<int> candidates;            ///< the deviations with a prior uncertainty
  std::vector<double> candidate_scales;   ///< their prior standard uncertainties
  std::vector<int> parameters;            ///< those planned for
  std::vector<double> scales;             ///< their prior standard uncertainties
};

PlanDeviations plan_deviations(const Config& config, const PlanAnalysisOptions& o, const std::vector<Eigen::Vector3d>& candidates) {
  // The deviations to plan for: those identifiable from all candidates together (in the
  // instrument frame what the registration cannot explain), columns scaled by the config's prior
  // standard uncertainties.
  PlanDeviations d;
  const bool instrument = o.frame == MeasurementFrame::instrument;
  const auto prior = prior_of_config(config);
  Eigen::MatrixXd& J = d.J;
  Eigen::MatrixXd& Jr = d.Jr;
  J.resize(3 * static_cast<Eigen::Index>(candidates.size()), kParameterCount);
  Jr.resize(3 * static_cast<Eigen::Index>(candidates.size()), instrument ? 6 : 0);
  std::vector<int>& cand = d.candidates;
  std::vector<double>& cand_scale = d.candidate_scales;
  {
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const ForwardResult<double> fk = forward_kinematics_commanded(config.model.geometry, candidates[c]);
      const PredictedPoint p = predict_tool_point(config.model.geometry, ParameterVector<double>::Zero(), candidates[c], fk.pose);
      if (p.status != Status::ok) throw KinematicsError(format("plan: candidate %zu: %s", c + 1, status_message(p.status).c_str()));
      J.middleRows(static_cast<Eigen::Index>(3 * c), 3) = p.J_Q_theta / o.sigma;
      if (instrument) Jr.middleRows(static_cast<Eigen::Index>(3 * c), 3) = registration_jacobian_at_identity(p.point) / o.sigma;
    }
    for (int k = 0; k < kParameterCount; ++k)
      if (prior(k, k) > 0.0) {
        cand.push_back(k);
        cand_scale.push_back(std::sqrt(prior(k, k)));
      }
    if (cand.empty()) throw UsageError("plan: the config's inputs give no deviation prior uncertainty");
    // calibrate --params auto's criterion: a combination counts when the measurements know it
    // better than its prior (scaled singular value above --min-sv's default 1). The candidates'
    // information is scaled to that of --poses measurements spread like them, so the count is
    // the one a calibration from this plan's poses would identify (not every combination the
    // rank of all candidates together could).
    const double per_plan = std::sqrt(static_cast<double>(o.poses) / static_cast<double>(candidates.size()));
    const Identifiability id =
        analyse_identifiability(J * per_plan, Jr * per_plan, cand, cand_scale, 1e-6, CalibrationOptions{}.min_singular_value);
    d.parameters = id.identifiable;
    if (d.parameters.empty())
      throw UsageError(format("plan: %d poses at --sigma %g mm know no deviation better than the config's prior: more poses, or a "
                              "smaller sigma", o.poses, o.sigma));
    for (int k : d.parameters) d.scales.push_back(std::sqrt(prior(k, k)));
  }
  return d;
}

/// The plan, made again for the deviations its own poses identify until the two agree.
PlanResult planned(const Config& config, const std::vector<Eigen::Vector3d>& candidates, PlanOptions& po, PlanDeviations& d) {
  // The plan's own poses inform more than the candidates' average: the deviations that
  // calibrate --params auto identifies from the chosen poses are planned for again, until the
  // two agree (at most three rounds), so that the plan says what the calibration will do.
  const auto prior = prior_of_config(config);
  PlanResult r;
  for (int round = 0; round < 3; ++round) {
    r = plan_measurements(config.model.geometry, candidates, po);
    if (!r.ok) throw UsageError("plan: " + r.message);
    Eigen::MatrixXd Jc(3 * r.chosen.size(), kParameterCount), Jrc(3 * r.chosen.size(), d.Jr.cols());
    for (std::size_t i = 0; i < r.chosen.size(); ++i) {
      Jc.middleRows(static_cast<Eigen::Index>(3 * i), 3) = d.J.middleRows(3 * static_cast<Eigen::Index>(r.chosen[i]), 3);
      if (d.Jr.cols() > 0) Jrc.middleRows(static_cast<Eigen::Index>(3 * i), 3) = d.Jr.middleRows(3 * static_cast<Eigen::Index>(r.chosen[i]), 3);
    }
    const std::vector<int> identified =
        analyse_identifiability(Jc, Jrc, d.candidates, d.candidate_scales, 1e-6, CalibrationOptions{}.min_singular_value).identifiable;
    if (identified == d.parameters || identified.empty()) break;
    d.parameters = identified;
    d.scales.clear();
    for (int k : d.parameters) d.scales.push_back(std::sqrt(prior(k, k)));
    po.parameters = d.parameters;
    po.scales = d.scales;
  }
  return r;
}

}  // namespace

PlanSummary compute(const Config& config, const PlanAnalysisOptions& o) {
  check_bounds("--poses", o.poses, bounds::plan_poses);
  check_bounds("--candidates", o.candidates, bounds::plan_candidates);
  check_bounds("--sigma", o.sigma, bounds::noise);
  check_bounds("--random-plans", o.random_plans, bounds::random_plans);
  const Cube& cube = require_cube_in_workspace(config, "plan");
  PlanOptions po;
  po.criterion = plan_criterion(o.criterion);
  if (o.poses > o.candidates) throw UsageError(format("plan: --poses %d exceeds --candidates %d", o.poses, o.candidates));
  const std::vector<Eigen::Vector3d> candidates = commanded_in_cube(config, o.candidates, o.seed, "plan");
  PlanDeviations d = plan_deviations(config, o, candidates);
  const bool instrument = o.frame == MeasurementFrame::instrument;
  po.poses = o.poses;
  po.instrument = instrument;
  po.parameters = d.parameters;
  po.scales = d.scales;
  po.sigma_mm = o.sigma;
  po.seed = o.seed;
  po.random_plans = o.random_plans;
  if (po.criterion == PlanCriterion::G)
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        for (int k = 0; k < 5; ++k)
          po.grid.push_back(cube.lower() + cube.side * Eigen::Vector3d(i, j, k) / 4.0);
  const PlanResult r = planned(config, candidates, po, d);
  std::vector<double> rnd = r.random_criteria;
  std::sort(rnd.begin(), rnd.end());
  PlanSummary s;
  s.config_source = config.source;
  s.poses = o.poses;
  s.candidates = o.candidates;
  s.criterion = o.criterion;
  s.minimise = po.criterion == PlanCriterion::A || po.criterion == PlanCriterion::G;
  s.frame = o.frame;
  s.sigma = o.sigma;
  for (int k : d.parameters) s.parameters.push_back(parameter_name(k));
  s.value = r.criterion;
  s.random_plans = rnd.size();
  s.random_median = rnd.empty() ? 0.0 : rnd[rnd.size() / 2];
  s.random_best = rnd.empty() ? 0.0 : (s.minimise ? rnd.front() : rnd.back());
  s.exchanges = r.exchanges;
  s.seconds = r.seconds;
  s.chosen = r.chosen;
  s.out = o.out;
  s.csv = format("# tricept-unc plan: %d of %d candidates in the cube, criterion %s = %.6g (random plans: median %.6g, best %.6g)\n",
                 o.poses, o.candidates, o.criterion.c_str(), r.criterion, s.random_median, s.random_best);
  s.csv += "id,x,y,z,A0,A1,A-1\n";
  for (std::size_t i = 0; i < r.chosen.size(); ++i) {
    const Eigen::Vector3d& c = candidates[static_cast<std::size_t>(r.chosen[i])];
    const ForwardResult<double> fk = forward_kinematics_commanded(config.model.geometry, c);
    s.csv += format("p%zu,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f\n", i + 1, fk.point[0], fk.point[1], fk.point[2], c[0], c[1], c[2]);
  }
  return s;
}

nlohmann::ordered_json to_json(const PlanSummary& s) {
  nlohmann::ordered_json j;
  j["command"] = "plan";
  j["config"] = s.config_source;
  j["poses"] = s.poses;
  j["candidates"] = s.candidates;
  j["criterion"] = s.criterion;
  j["frame"] = name_of(s.frame);
  j["value"] = s.value;
  j["random"] = {{"plans", s.random_plans}, {"median", s.random_median}, {"best", s.random_best}};
  j["parameters"] = s.parameters;
  j["exchanges"] = s.exchanges;
  j["seconds"] = s.seconds;
  j["chosen"] = s.chosen;
  if (!s.out.empty()) j["out"] = s.out;
  return j;
}

std::string to_text(const PlanSummary& s) {
  const bool instrument = s.frame == MeasurementFrame::instrument;
  std::string t = format("Measurement plan: %d of %d candidate poses in the cube, config %s\n", s.poses, s.candidates, s.config_source.c_str());
  t += format("planned for %zu deviations: those calibrate --params auto identifies from %d poses of sigma %g mm (known better "
              "than their prior)%s; criterion %s%s\n",
              s.parameters.size(), s.poses, s.sigma, instrument ? " (instrument frame: the registration identified with them)" : "",
              s.criterion.c_str(), s.minimise ? " (smaller is better)" : " (larger is better)");
  t += format("plan: %.6g   random plans of %d poses (%zu): median %.6g, best %.6g\n", s.value, s.poses, s.random_plans, s.random_median,
              s.random_best);
  t += format("%d exchanges, %.3f s\n", s.exchanges, s.seconds);
  if (s.out.empty()) t += s.csv; else t += "poses written to " + s.out + "\n";
  return t;
}

Result plan(const Config& config, const PlanAnalysisOptions& o) {
  const PlanSummary s = compute(config, o);
  if (!s.out.empty()) write_file_atomic(s.out, s.csv);
  Result result = rendered(s, o.json);
  return result;
}

}  // namespace tricept::app
