// The report's budget over the cube: each input's share of each variance (BudgetSummary).
#include "report/sections.hpp"
#include "app/options.hpp"
#include "io/output.hpp"

namespace tricept::app::report_sections {

BudgetSummary budget_summary(const Config& config) {
  BudgetOptions o;
  o.cube = true;
  return compute(config, o);
}

std::size_t dominant_entry(const std::vector<long>& counts) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < counts.size(); ++i)
    if (counts[i] > counts[best]) best = i;
  return best;
}

Section budget_section(const Config& config, const BudgetSummary& d, Facts& facts) {
  require_cube(config, "report");
  Section s;
  const CubeBudget& cube = *d.over_cube;
  const CubeBalance& balance = cube.balance;
  const double points = static_cast<double>(cube.grid) * cube.grid * cube.grid;
  // The non-negative terms (an uncorrelated input alone, a correlated group by its principal
  // directions): for correlated inputs their own c^2 u^2 are no shares of the variance.
  const std::size_t rows_total = d.directions.size();
  bool correlated = false;
  for (const BudgetDirection& t : d.directions) correlated = correlated || t.inputs.size() > 1;
  std::string figs, reading;
  for (int k = 0; k < 3; ++k) {
    std::vector<html::RangeBar> bars;
    const std::size_t top_row = dominant_entry(balance.tdominant[k]);
    const std::string top = direction_name(d.directions[top_row], d.inputs);
    const double top_fraction = static_cast<double>(balance.tdominant[k][top_row]) / points;
    for (std::size_t t = 0; t < rows_total; ++t) {
      html::RangeBar b;
      b.label = direction_name(d.directions[t], d.inputs);
      b.lo = 100 * balance.tlo[k][t];
      b.hi = 100 * balance.thi[k][t];
      const double f = static_cast<double>(balance.tdominant[k][t]) / points;
      b.note = f > 0 ? format("dominates at %.0f %%", 100 * f) : "";
      if (rows_total <= 12 || b.hi >= 1.0) bars.push_back(b);
    }
    figs += html::svg_range_bars(bars, "share of u(" + std::string(kAxisNames[k]) + ")^2 [%]", 100.0,
                                 "Budget of " + std::string(kAxisNames[k]) + " over the cube");
    reading += format("%s%s dominates u(%s) at %.0f %% of the grid", k ? "; " : "", top.c_str(), kAxisNames[k], 100 * top_fraction);
    facts.dominant.push_back(format("%s dominates u(%s) on %.0f %% of the cube (%.0f-%.0f %% of its variance)", top.c_str(), kAxisNames[k],
                                    100 * top_fraction, 100 * balance.tlo[k][top_row], 100 * balance.thi[k][top_row]));
  }
  s.reading = reading + ".";
  s.body = "<div class=\"figs col\">" + figs + "</div><p class=\"caption\">Each input's share of each variance: its range over a " +
           std::to_string(cube.grid) + "<sup>3</sup> grid of the cube (bar), and where it is the largest share." +
           (rows_total > 12 ? " Terms whose share stays below 1 % are left out." : "") +
           (correlated ? " Correlated inputs enter by their groups' principal directions (combinations of the inputs in units of their "
                         "standard uncertainties): every term's share is non-negative and they add up to 100 % at each point." : "") +
           "</p>";
  return s;
}

}  // namespace tricept::app::report_sections
