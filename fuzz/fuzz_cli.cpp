// libFuzzer target: the command line (CLI11 parsing, number parsing, option checks). The input is
// split at newlines into at most 12 arguments. The point-level commands (ik, fk, point, budget at a
// point) also run, so their numeric paths see the parsed numbers; the long ones (sweep, maps, mc,
// cube, budget --cube) and --config (which reads files) are only parsed.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "cli/commands.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;
  std::vector<std::string> args = {"tricept-unc"};
  std::string current;
  for (std::size_t i = 0; i < size && args.size() < 13; ++i) {
    const char ch = static_cast<char>(data[i]);
    if (ch == '\n') {
      args.push_back(current);
      current.clear();
    } else {
      current += ch;
    }
  }
  if (args.size() < 13) args.push_back(current);
  bool run = args.size() > 1 && (args[1] == "ik" || args[1] == "fk" || args[1] == "point" || args[1] == "budget");
  for (const std::string& a : args)
    if (a.rfind("--config", 0) == 0 || a.rfind("-c", 0) == 0 || a == "--cube" || a.rfind("--out", 0) == 0) run = false;
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  const int rc = tricept::cli::run_cli(static_cast<int>(argv.size()), argv.data(), run);
  if (rc != 0 && rc != 2 && rc != 3) std::abort();  // 1 means an internal error: a finding
  return 0;
}
