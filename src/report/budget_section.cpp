// The report's budget over the cube: each input's share of each variance.
#include "report/sections.hpp"
#include "app/options.hpp"
#include "io/output.hpp"

namespace tricept::app::report_sections {

ordered_json budget_document(const Config& config) {
  BudgetOptions o;
  o.cube = true;
  o.json = true;
  return app::budget(config, o).document;
}

/// The input that dominates a coordinate's variance at the most points of the cube (the first of
/// equals), from the rows of a `budget --cube` document's coordinate.
std::size_t dominant_input(const ordered_json& rows) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i]["dominant_fraction"].get<double>() > rows[best]["dominant_fraction"].get<double>()) best = i;
  return best;
}

Section budget_section(const Config& config, const ordered_json& d, Facts& facts) {
  require_cube(config, "report");
  Section s;
  std::string figs, reading;
  const bool has_terms = d["budget"][0].contains("terms");
  const std::size_t rows_total = has_terms ? d["budget"][0]["terms"].size() : d["budget"][0]["inputs"].size();
  bool correlated = false;
  if (has_terms)
    for (const auto& t : d["budget"][0]["terms"]) correlated = correlated || t["combination"].size() > 1;
  for (int k = 0; k < 3; ++k) {
    const ordered_json& c = d["budget"][k];
    // The non-negative terms (an uncorrelated input alone, a correlated group by its principal
    // directions): for correlated inputs their own c^2 u^2 are no shares of the variance.
    const ordered_json& rows = c.contains("terms") ? c["terms"] : c["inputs"];
    const char* key = c.contains("terms") ? "name" : "input";
    std::vector<html::RangeBar> bars;
    const ordered_json& top_row = rows[dominant_input(rows)];
    const std::string top = top_row[key].get<std::string>();
    const double top_fraction = top_row["dominant_fraction"].get<double>();
    for (const auto& r : rows) {
      html::RangeBar b;
      b.label = r[key].get<std::string>();
      b.lo = 100 * r["share_min"].get<double>();
      b.hi = 100 * r["share_max"].get<double>();
      const double f = r["dominant_fraction"].get<double>();
      b.note = f > 0 ? format("dominates at %.0f %%", 100 * f) : "";
      if (rows.size() <= 12 || b.hi >= 1.0) bars.push_back(b);
    }
    figs += html::svg_range_bars(bars, "share of u(" + std::string(kAxisNames[k]) + ")^2 [%]", 100.0,
                                 "Budget of " + std::string(kAxisNames[k]) + " over the cube");
    reading += format("%s%s dominates u(%s) at %.0f %% of the grid", k ? "; " : "", top.c_str(), kAxisNames[k], 100 * top_fraction);
    facts.dominant.push_back(format("%s dominates u(%s) on %.0f %% of the cube (%.0f-%.0f %% of its variance)", top.c_str(), kAxisNames[k],
                                    100 * top_fraction, 100 * top_row["share_min"].get<double>(), 100 * top_row["share_max"].get<double>()));
  }
  s.reading = reading + ".";
  s.body = "<div class=\"figs col\">" + figs + "</div><p class=\"caption\">Each input's share of each variance: its range over a " +
           std::to_string(d["grid"].get<int>()) + "<sup>3</sup> grid of the cube (bar), and where it is the largest share." +
           (rows_total > 12 ? " Terms whose share stays below 1 % are left out." : "") +
           (correlated ? " Correlated inputs enter by their groups' principal directions (combinations of the inputs in units of their "
                         "standard uncertainties): every term's share is non-negative and they add up to 100 % at each point." : "") +
           "</p>";
  return s;
}

}  // namespace tricept::app::report_sections
