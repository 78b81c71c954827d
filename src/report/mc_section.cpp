// The report's Monte Carlo validation of the GUM result at the cube's points (McSummary).
#include <algorithm>
#include <cmath>

#include "report/sections.hpp"
#include "app/mc.hpp"
#include "app/options.hpp"
#include "io/output.hpp"

namespace tricept::app::report_sections {

Section mc_section(const Config& config, long trials, Facts& facts, const std::atomic<bool>* cancel) {
  require_cube(config, "report");
  McOptions mo;
  mo.cancel = cancel;
  mo.cube = true;
  mo.trials = trials;
  const McSummary d = compute(config, mo);
  Section s;
  html::Table t{format("Monte Carlo (JCGM 101, %ld trials a point, seed 1) through the exact forward kinematics against the GUM "
                       "result: standard uncertainties [um] and the validation of the GUM's 95 %% interval (JCGM 101 section 8)",
                       trials),
                {"point", "u MC (Qx, Qy, Qz)", "u GUM (Qx, Qy, Qz)", "max(d_low, d_high) / delta", "validated"}, {}};
  int passed = 0, total = 0;
  double worst_ratio = 0.0;
  std::string left_out;  // points where drawn machines found no pose (left out of their trials)
  for (const McPoint& p : d.points) {
    if (const long n = p.mc.failed_trials; n > 0)
      left_out += format("%s%s: %ld of %ld", left_out.empty() ? "" : "; ", p.name.c_str(), n, n + p.mc.trials);
    std::string mc, gum, ratio, ok;
    bool all = true;
    for (int k = 0; k < 3; ++k) {
      const GumValidation& v = p.validation[static_cast<std::size_t>(k)];
      mc += (k ? ", " : "") + um(std::sqrt(p.mc.covariance(k, k)));
      gum += (k ? ", " : "") + um(v.u_gum);
      const double r = std::max(v.d_low, v.d_high) / v.delta;
      worst_ratio = std::max(worst_ratio, r);
      ratio += (k ? ", " : "") + num(r, "%.2f");
      all = all && v.passed;
    }
    passed += all ? 1 : 0;
    ++total;
    t.rows.push_back({escape(p.name), mc, gum, ratio, all ? "yes" : "<b>no</b>"});
  }
  facts.mc_passed = passed;
  facts.mc_total = total;
  facts.mc_worst_ratio = worst_ratio;
  facts.mc_input_model = d.input_model;
  s.reading = passed == total
                  ? format("The GUM result is validated at all %d points (every coordinate within the numerical tolerance).", total)
                  : format("The GUM result is validated at %d of the %d points: its 95 %% interval ends differ from Monte Carlo's by "
                           "up to %.1f times the numerical tolerance.",
                           passed, total, worst_ratio);
  s.body = html::table(t) + "<p>Inputs drawn as: " + escape(d.input_model) +
           ". A ratio above 1 means the GUM interval's end differs from Monte Carlo's by more than the tolerance delta "
           "(for rectangular inputs the GUM's normal interval is wider than the true one: JCGM 101's own example).</p>";
  if (!left_out.empty())
    s.body += "<p>Drawn machines that found no pose at a point (their forward kinematics failed) are left out of its trials while "
              "they are at most 0.1 % of them: " + escape(left_out) + ".</p>";
  return s;
}

}  // namespace tricept::app::report_sections
