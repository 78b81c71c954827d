#pragma once
/// \file
/// `certify` as a typed result: certified bounds of U_y over the config's cube by interval branch
/// and bound, with the premises (reach, no singular pose, rods in stroke) proved on the whole
/// cube, and the verdict against a specification; what the command line renders.

#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "tricept/certify/certify.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept::app {

/// What `certify` found: the certified bounds (CertifyResult), the route, the bounds and attained
/// values of U_y as matrices, whether every bound converged, U = k sqrt(lambda_max) [um] bounded
/// and attained, and the verdict against --spec-um ("" without one).
struct CertifySummary {
  std::string config_source;
  Cube cube;                 ///< [mm]
  double tolerance = 0.0;    ///< each gap's target, a share of its range
  double coverage_factor = 2.0;
  double spec_um = 0.0;      ///< [um], 0: none
  double stroke_min = 0.0, stroke_max = 0.0;  ///< [mm]
  CertifyResult r;
  bool closed_form = false;  ///< the paper's eq. (20), else the full model's implicit function theorem
  Eigen::Matrix3d lower, upper, attained_min, attained_max;  ///< [mm^2]
  bool converged = false;
  double U_bound = 0.0, U_attained = 0.0;  ///< [um]
  const char* verdict = "";                ///< pass, fail, undecided, or "" without --spec-um
};

/// The options checked, the cube checked to lie in the workspace, the premises and the bounds
/// (exit 3 where a premise fails or is not certified; SIGINT or the token stops it).
CertifySummary compute(const Config& config, const CertifyAnalysisOptions& o);
nlohmann::ordered_json to_json(const CertifySummary& s);
std::string to_text(const CertifySummary& s);

}  // namespace tricept::app
