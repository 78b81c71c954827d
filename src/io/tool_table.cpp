// LinuxCNC's tool table for path and compensate (--tool-table): its tools' Z offsets.
#include "io/tool_table.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "io/csv.hpp"
#include "io/errors.hpp"
#include "io/text.hpp"

namespace tricept::app {

ToolTable read_tool_table(const std::string& path, const std::string& prefix) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw UsageError(prefix + "--tool-table: cannot read '" + path + "': " + std::strerror(errno));
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(f, std::fclose);
  return read_tool_table(f, path, prefix);
}

ToolTable read_tool_table(std::FILE* f, const std::string& path, const std::string& prefix) {
  LineReader lines(f, path, 4096, prefix + "--tool-table ", 1 << 24);
  ToolTable table;
  table.source = path;
  std::string_view raw;
  while (lines.next(raw)) {
    const std::string_view code = raw.substr(0, raw.find(';'));
    int tool = -1;
    double z = 0.0;
    bool any = false;
    std::size_t k = 0;
    while (k < code.size()) {
      const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(code[k])));
      if (c == ' ' || c == '\t' || c == '\r') {
        ++k;
        continue;
      }
      const long column = static_cast<long>(k) + 1;
      if (!std::strchr("TPXYZABCUVWDIJQ", c) || c == '\0')
        lines.fail(std::string("unknown word '") + code[k] + "' (a tool line: T<n> P<pocket> Z<offset> D<diameter> ;comment)", column);
      std::size_t e = k + 1;
      while (e < code.size() && !std::isspace(static_cast<unsigned char>(code[e]))) ++e;
      const std::string number(code.substr(k + 1, e - k - 1));
      double v = 0.0;
      if (const NumberStatus st = read_number(number, v); st != NumberStatus::ok)
        lines.fail(std::string("word ") + c + ": '" + number + "' is " + (st == NumberStatus::empty ? "not a number" : number_problem(st)), column);
      if (c == 'T') {
        if (tool >= 0) lines.fail("a second T word on one line", column);
        if (!(v >= 0 && v <= 99999 && v == std::floor(v))) lines.fail("T" + number + ": a tool number is a whole number from 0 to 99999", column);
        tool = static_cast<int>(v);
      } else if (c == 'Z') {
        if (!(std::abs(v) <= 1000.0)) lines.fail("Z" + number + ": a tool's Z offset is at most 1000 mm either way", column);
        z = v;
      } else if (std::strchr("XYABCUVW", c) && v != 0.0) {
        lines.fail(std::string("an offset on ") + c + ": only Z (the tool's length, applied along its axis) is supported", column);
      }
      any = true;
      k = e;
    }
    if (!any) continue;  // a blank or comment line
    if (tool < 0) lines.fail("a tool line without its T word");
    if (!table.z_offset.emplace(tool, z).second) lines.fail("tool " + std::to_string(tool) + " given twice");
  }
  return table;
}

}  // namespace tricept::app
