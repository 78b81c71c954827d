// The report's provenance: what produced it, the config and its SHA-256.
#include <chrono>
#include <ctime>

#include "report/sections.hpp"
#include "io/output.hpp"
#include "io/sha256.hpp"
#include "tricept/version.hpp"

namespace tricept::app::report_sections {

Section provenance_section(const Config& config, const std::string& invocation) {
  const std::string& config_text = config.text;
  Section s;
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  s.reading = "What produced this report.";
  html::Table t{"", {}, {}};
  t.rows.push_back({"tricept", escape(std::string("tricept-unc ") + kVersion)});
  t.rows.push_back({"date", date});
  t.rows.push_back({"command", "<code>" + escape(invocation) + "</code>"});
  t.rows.push_back({"config", escape(config.source)});
  t.rows.push_back({"config SHA-256", "<code data-k=\"config-sha256\">" + sha256_hex(config_text) + "</code>"});
  s.body = html::table(t) + "<details open><summary>The config</summary><pre>" + escape(config_text) + "</pre></details>";
  return s;
}

}  // namespace tricept::app::report_sections
