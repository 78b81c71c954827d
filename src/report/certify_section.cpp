// The report's certified bounds of U_y over the cube (CertifySummary).
#include "report/sections.hpp"
#include "app/certify.hpp"
#include "app/options.hpp"
#include "io/output.hpp"

namespace tricept::app::report_sections {

Section certify_section(const Config& config, double tolerance, Facts& facts, const std::atomic<bool>* cancel) {
  require_cube(config, "report");
  CertifyAnalysisOptions co;
  co.cancel = cancel;
  co.tolerance = tolerance;
  const CertifySummary d = compute(config, co);
  const CertifyResult& r = d.r;
  Section s;
  html::Table t{"Certified bounds of U_y [mm<sup>2</sup>] over the whole cube (interval branch and bound): no point of the cube lies "
                "beyond a bound; the attained value is reached at the point given",
                {"element", "certified min", "attained min", "gap / range", "certified max", "attained max", "gap / range"}, {}};
  for (std::size_t e = 0; e < 6; ++e) {
    const CertifiedBound &lo = r.min[e], &hi = r.max[e];
    const double range = hi.attained - lo.attained;
    const auto gap = [&](const CertifiedBound& b) { return num(range > 0 ? b.gap / range : 0.0, "%.1e"); };
    t.rows.push_back({escape(kElements[e]), e4(lo.bound), e4(lo.attained), gap(lo), e4(hi.bound), e4(hi.attained), gap(hi)});
  }
  const CertifiedBound& lam = r.largest_uncertainty;
  facts.certified_bound_mm = lam.bound;
  facts.certified_attained_mm = lam.attained;
  facts.certified_at = lam.where;
  s.reading = format("Certified: sqrt(lambda_max(U_y)) <= %.4f um everywhere in the cube (%.4f um attained), %s.", 1e3 * lam.bound,
                     1e3 * lam.attained, d.converged ? "every gap within the tolerance" : "NOT every gap within the tolerance");
  s.body = html::table(t) + format("<p>%ld boxes, tolerance %g of each range, route: %s.</p>", r.boxes, tolerance,
                                   d.closed_form ? "closed form (eq. 20)" : "implicit function theorem of the full model");
  return s;
}

}  // namespace tricept::app::report_sections
