// The report's sweep: the extremes of U_y over the cube (SweepSummary), beside the paper's eq. (24).
#include <cmath>

#include "report/sections.hpp"
#include "app/options.hpp"
#include "app/sweep.hpp"
#include "io/config.hpp"
#include "io/output.hpp"
#include "app/model.hpp"

namespace tricept::app::report_sections {

/// True for the paper's machine, inputs and cube (its eq. 24 applies).
bool is_papers_config(const Config& config) {
  const Config paper = paper_config();
  const std::optional<CircularDesign> d = closed_form_design(config), p = closed_form_design(paper);
  return d && p && config.cube && paper.cube && config.cube->center == paper.cube->center && config.cube->side == paper.cube->side &&
         config.U_x == paper.U_x && d->base_radius == p->base_radius && d->platform_radius == p->platform_radius &&
         d->stroke_min == p->stroke_min && d->stroke_max == p->stroke_max && d->tool == p->tool;
}

Section sweep_section(const Config& config, const std::atomic<bool>* cancel) {
  require_cube(config, "report");
  SweepAnalysisOptions so;
  so.cancel = cancel;
  const SweepSummary d = compute(config, so);
  const SweepResult& r = d.result;
  Section s;
  const bool base = d.want_base, direct = d.want_direct;
  // The paper's printed eq. (24) (tests/test_sweep.cpp checks the base method against it).
  const double paper_lo[6] = {0.0000185, -7.0896e-6, -7.3262e-6, 0.0000185, -7.3394e-6, 0.0000038};
  const double paper_hi[6] = {0.0000368, 7.0896e-6, 7.2188e-6, 0.0000370, 7.3394e-6, 0.0000138};
  const bool paper = base && is_papers_config(config);
  std::vector<std::string> head = {"U<sub>y</sub> element"};
  if (direct) head.insert(head.end(), {"direct: min", "direct: max", "min at Q [mm]", "max at Q [mm]"});
  if (base) head.insert(head.end(), {"base (eq. 24): min", "base: max"});
  if (paper) head.insert(head.end(), {"paper's eq. (24): min", "max"});
  html::Table t{"The extremes of U_y [mm<sup>2</sup>] over the cube along rays of fixed (alpha, beta): the direct method's true "
                "range and the paper's base-matrix method's enclosure",
                head, {}};
  for (int e = 0; e < 6; ++e) {
    std::vector<std::string> row = {kElements[e]};
    const int k = kElementRow[e], l = kElementCol[e];
    if (direct) {
      row.push_back(cell(format("sweep-direct-min-%d%d", k, l), e4(d.direct_lo(k, l))));
      row.push_back(cell(format("sweep-direct-max-%d%d", k, l), e4(d.direct_hi(k, l))));
      row.push_back(point_text(to_json_vector(r.min[static_cast<std::size_t>(kDirectOffset + e)].point)));
      row.push_back(point_text(to_json_vector(r.max[static_cast<std::size_t>(kDirectOffset + e)].point)));
    }
    if (base) {
      row.push_back(cell(format("sweep-base-min-%d%d", k, l), e4(d.base_lo(k, l))));
      row.push_back(cell(format("sweep-base-max-%d%d", k, l), e4(d.base_hi(k, l))));
    }
    if (paper) {
      row.push_back(e4(paper_lo[e]));
      row.push_back(e4(paper_hi[e]));
    }
    t.rows.push_back(row);
  }
  const Eigen::Matrix3d &lo = direct ? d.direct_lo : d.base_lo, &hi = direct ? d.direct_hi : d.base_hi;
  const auto u = [](double variance) { return 1e3 * std::sqrt(std::max(variance, 0.0)); };  // [um]
  s.reading = format("Over the cube u(Qx) lies in [%.4f, %.4f] um, u(Qy) in [%.4f, %.4f] um and u(Qz) in [%.4f, %.4f] um (%s method).",
                     u(lo(0, 0)), u(hi(0, 0)), u(lo(1, 1)), u(hi(1, 1)), u(lo(2, 2)), u(hi(2, 2)), direct ? "direct" : "base");
  s.body = html::table(t) + format("<p>%ld rays of a %dx%d grid over (alpha, beta) cross the cube; %ld ray analyses, %ld evaluations "
                                   "(%s).%s</p>",
                                   r.grid_rays, d.grid, d.grid, r.rays, r.evaluations,
                                   d.model.closed_form ? "closed form (eq. 20)" : "autodiff of the full model",
                                   paper ? " The paper prints its eq. (24) to two or three significant digits on the diagonal "
                                           "and five off it; the base method reproduces every printed value."
                                         : "");
  return s;
}

}  // namespace tricept::app::report_sections
