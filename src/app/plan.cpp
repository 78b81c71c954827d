// tricept-unc plan: choose the poses to measure for a calibration (optimal design).
#include <algorithm>

#include "io/calibrated_config.hpp"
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

Result plan(const Config& config, const PlanAnalysisOptions& o) {
  Result result;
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
  const bool minimise = po.criterion == PlanCriterion::A || po.criterion == PlanCriterion::G;
  const double median = rnd.empty() ? 0.0 : rnd[rnd.size() / 2];
  const double best_random = rnd.empty() ? 0.0 : (minimise ? rnd.front() : rnd.back());

  std::string csv = format("# tricept-unc plan: %d of %d candidates in the cube, criterion %s = %.6g (random plans: median %.6g, best %.6g)\n",
                           o.poses, o.candidates, o.criterion.c_str(), r.criterion, median, best_random);
  csv += "id,x,y,z,A0,A1,A-1\n";
  for (std::size_t i = 0; i < r.chosen.size(); ++i) {
    const Eigen::Vector3d& c = candidates[static_cast<std::size_t>(r.chosen[i])];
    const ForwardResult<double> fk = forward_kinematics_commanded(config.model.geometry, c);
    csv += format("p%zu,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f\n", i + 1, fk.point[0], fk.point[1], fk.point[2], c[0], c[1], c[2]);
  }
  if (!o.out.empty()) write_file_atomic(o.out, csv);

  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "plan";
    j["config"] = config.source;
    j["poses"] = o.poses;
    j["candidates"] = o.candidates;
    j["criterion"] = o.criterion;
    j["frame"] = name_of(o.frame);
    j["value"] = r.criterion;
    j["random"] = {{"plans", rnd.size()}, {"median", median}, {"best", best_random}};
    nlohmann::ordered_json ps = nlohmann::ordered_json::array();
    for (int k : d.parameters) ps.push_back(parameter_name(k));
    j["parameters"] = ps;
    j["exchanges"] = r.exchanges;
    j["seconds"] = r.seconds;
    j["chosen"] = r.chosen;
    if (!o.out.empty()) j["out"] = o.out;
    result.document = j;
  } else {
    std::string s = format("Measurement plan: %d of %d candidate poses in the cube, config %s\n", o.poses, o.candidates, config.source.c_str());
    s += format("planned for %zu deviations: those calibrate --params auto identifies from %d poses of sigma %g mm (known better "
                "than their prior)%s; criterion %s%s\n",
                d.parameters.size(), o.poses, o.sigma, instrument ? " (instrument frame: the registration identified with them)" : "",
                o.criterion.c_str(), minimise ? " (smaller is better)" : " (larger is better)");
    s += format("plan: %.6g   random plans of %d poses (%zu): median %.6g, best %.6g\n", r.criterion, o.poses, rnd.size(), median, best_random);
    s += format("%d exchanges, %.3f s\n", r.exchanges, r.seconds);
    if (o.out.empty()) s += csv; else s += "poses written to " + o.out + "\n";
    result.text += (s);
  }
  return finish(result, kExitOk);
}

}  // namespace tricept::app
