#pragma once
/// \file
/// `sweep` as a typed result: the extrema of U_y over the config's cube along rays of fixed
/// (alpha, beta), by the paper's base-matrix method (eq. 24) and directly, with the stroke check
/// of the whole cube; what the command line renders as its --json document or its table.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/stiffness.hpp"
#include "app/temperature.hpp"
#include "tricept/sweep/sweep.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept::app {

/// Everything the sweep found, with what its renderings show of its options and config.
struct SweepSummary {
  std::string config_source;
  Cube cube;                              ///< the config's cube [mm]
  int grid = 0, samples = 0;              ///< rays a side, samples a ray
  double coverage_factor = 2.0;           ///< k of U = k sqrt(lambda_max)
  double spec_um = 0.0;                   ///< --spec-um [um], 0: none
  std::vector<std::string> inputs;        ///< x's names
  double stroke_min = 0.0, stroke_max = 0.0;  ///< [mm]
  bool want_direct = false, want_base = false;
  SweepModel model;
  SweepResult result;
  Eigen::Matrix3d base_lo, base_hi, direct_lo, direct_hi;  ///< the methods' bounds of U_y [mm^2]
  std::vector<double> base_weights;       ///< U_x(p, q) of each base matrix (model.base)
  double margin = 0.0;                    ///< the cube's stroke margin [mm]
  int worst_rod = 0;
  bool worst_is_max = false;
  /// Upper bound on lambda_max(U_y) [mm^2] over the cube from the base method's enclosure of
  /// U_y (`enclosure_largest_eigenvalue`); set with the base method.
  double base_lambda_bound = 0.0;
  /// With the config's loads: the largest deflection over the cube (stiffness --cube's search),
  /// a systematic error beside U_y, not in it and not compensated.
  std::optional<StiffnessExtremum> largest_deflection;
  /// With the config's loads: the largest sqrt(lambda_max(U_y + U_d)) over the cube [mm] and where
  /// (the deflection's uncertainty joins U_y; the deflection itself stays beside it).
  std::optional<StiffnessExtremum> worst_under_load;
  std::vector<TemperatureReading> temperatures;  ///< --temperature: the machine's as measured

  /// The rod length nearest its stroke's end over the cube.
  const Extremum& worst_rod_extremum() const { return (worst_is_max ? result.max : result.min)[model.rod_offset() + worst_rod]; }
  /// The largest lambda_max(U_y) over the cube [mm^2] (the direct method's, attained) and where.
  const Extremum& worst_case() const { return result.max[static_cast<std::size_t>(model.lambda_offset())]; }
  /// U = k sqrt(lambda_max) at the worst case [um].
  double expanded_um() const;
  /// Under load: U = k sqrt(lambda_max(U_y + U_d)) at its worst point [um] (0 without loads).
  double expanded_under_load_um() const { return worst_under_load ? 1e3 * coverage_factor * worst_under_load->value : 0.0; }
  /// The specification's verdict: U <= spec_um, and under the config's loads U of U_y + U_d too
  /// (true without a specification).
  bool passed() const { return !(spec_um > 0.0) || (expanded_um() <= spec_um && expanded_under_load_um() <= spec_um); }
};

/// The options checked, the cube checked to lie in the workspace, then the sweep (a progress bar
/// "sweep"; SIGINT or the token stops it).
SweepSummary compute(const Config& config, const SweepAnalysisOptions& o);
nlohmann::ordered_json to_json(const SweepSummary& s);
std::string to_text(const SweepSummary& s);

}  // namespace tricept::app
