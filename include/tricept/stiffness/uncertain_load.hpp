#pragma once
/// \file
/// The springs and loads with their uncertain entries (issue 53, docs/stiffness.md): the GUM's
/// deflection covariance U_d at a point, and the draws of a Monte Carlo trial or of a machine of a
/// predicted acceptance test, each deflected under its own springs and loads.

#include <vector>

#include <Eigen/Core>

#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/stiffness/loads.hpp"
#include "tricept/stiffness/parameters.hpp"
#include "tricept/stiffness/stiffness.hpp"
#include "tricept/uncertainty/random.hpp"
#include "tricept/uncertainty/type_b.hpp"

namespace tricept {

/// The nominal springs and loads, and those of their entries that carry an uncertainty.
struct UncertainLoad {
  StiffnessParameters springs;
  Loads loads;
  /// One uncertain spring or load: its entry in the stiffness inputs' list (stiffness_input,
  /// tricept/stiffness/parameters.hpp), its standard uncertainty and how its error is drawn, in
  /// the library's unit (N/mm, N/mm^2, mm^2, mm^4; N, N mm, kg).
  struct Input {
    int index = 0;
    double standard_uncertainty = 0.0;
    InputDistribution distribution;
  };
  std::vector<Input> inputs;

  /// Every input's entry is one of the list's.
  bool valid() const noexcept {
    for (const Input& in : inputs)
      if (in.index < 0 || in.index >= stiffness_input_count(loads)) return false;
    return true;
  }
};

/// The deflection at a point and its covariance.
struct DeflectionUnderLoad {
  Status status = Status::invalid_input;  ///< the stiffness's: `ok` or `out_of_stroke` with a deflection
  Eigen::Vector3d deflection = Eigen::Vector3d::Zero();  ///< dQ [mm], fixed frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< U_d = sum over the inputs of (c u)(c u)^T [mm^2]
};

/// The deflection of `machine` at Q under the nominal springs and loads, and U_d by the GUM from
/// the exact derivatives c = d dQ / d(entry) (deflection_input_sensitivity); a pose without a
/// stiffness (no pose, singular) is its status, with zeros.
inline DeflectionUnderLoad deflection_under_load(const UncertainLoad& load, const Geometry<double>& machine, const Eigen::Vector3d& Q) {
  DeflectionUnderLoad out;
  const PoseStiffness k = pose_stiffness(machine, load.springs, Q);
  out.status = k.status;
  if (k.status != Status::ok && k.status != Status::out_of_stroke) return out;
  const Deflection d = deflection(k, load_wrench(k, machine.tool, load.loads));
  out.deflection = d.tool;
  if (load.inputs.empty()) return out;
  const Eigen::Matrix<double, 3, Eigen::Dynamic> S = deflection_input_sensitivity(load.springs, k, d, load.loads);
  for (const UncertainLoad::Input& in : load.inputs) {
    const Eigen::Vector3d c_u = S.col(in.index) * in.standard_uncertainty;
    out.covariance += c_u * c_u.transpose();
  }
  return out;
}

/// A draw's springs and loads: the nominal ones plus each uncertain entry's draw from rng (every
/// one drawn, whatever the verdict, so the stream's use does not depend on the values); false when
/// a spring or a mass drawn is not positive. `loads` keeps its masses' capacity: no allocation
/// after the first draw.
inline bool draw_load(const UncertainLoad& load, TrialRng& rng, StiffnessParameters& springs, Loads& loads) {
  springs = load.springs;
  loads = load.loads;
  bool ok = true;
  for (const UncertainLoad::Input& in : load.inputs) {
    double* v = stiffness_input(springs, loads, in.index);
    *v += draw(rng, in.distribution.distribution, in.distribution.scale);
    if (stiffness_input_positive(in.index) && !(*v > 0.0)) ok = false;
  }
  return ok;
}

/// q [mm] moved by the tool point's deflection of `machine` there under springs and loads; false
/// (q unchanged) where its stiffness gives none (no pose, or singular).
inline bool add_deflection(const Geometry<double>& machine, const StiffnessParameters& springs, const Loads& loads,
                           Eigen::Vector3d& q) noexcept {
  const PoseStiffness k = pose_stiffness(machine, springs, q);
  const Deflection d = deflection(k, load_wrench(k, machine.tool, loads));
  if (!has_pose(d.status) || d.status == Status::singular) return false;
  q += d.tool;
  return true;
}

}  // namespace tricept
