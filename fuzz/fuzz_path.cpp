// libFuzzer target: the toolpath readers of `tricept-unc path` (CSV and G-code; the first byte
// picks the format, the second the densifying), then the batch uncertainty of what they accept.
// With bit 1 of the first byte, the input is a tool table (LinuxCNC's format, --tool-table), a
// NUL, then a G-code program that may use it (T, M6, G43 Hn, G49).
// Any crash, hang, leak, sanitizer report, exception other than UsageError, a non-finite point
// out of the reader, a tool length that is not one of the table's -Z (or 0), or a NaN out of the
// batch kernel is a finding.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "io/errors.hpp"
#include "io/path_input.hpp"
#include "tricept/batch.hpp"
#include "tricept/model/paper.hpp"

using namespace tricept;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  app::PathReaderOptions options;
  options.format = (data[0] & 1) ? app::PathFormat::gcode : app::PathFormat::csv;
  options.densify = (data[1] & 1) ? 0.5 + (data[1] >> 1) : 0.0;
  options.chord_tolerance = 0.05;
  options.max_line = 4096;
  const std::uint8_t* program = data + 2;
  std::size_t length = size - 2;
  app::ToolTable tools;
  if (data[0] & 2) {
    options.format = app::PathFormat::gcode;
    const std::uint8_t* nul = static_cast<const std::uint8_t*>(std::memchr(program, 0, length));
    if (nul == nullptr) return 0;
    std::FILE* t = fmemopen(const_cast<std::uint8_t*>(program), static_cast<std::size_t>(nul - program), "rb");
    if (t == nullptr) return 0;
    try {
      tools = app::read_tool_table(t, "fuzz.tbl", "fuzz: ");
    } catch (const app::UsageError&) {
      std::fclose(t);
      return 0;
    }
    std::fclose(t);
    for (const auto& [n, z] : tools.z_offset)
      if (n < 0 || n > 99999 || !(std::abs(z) <= 1000.0)) std::abort();
    options.tool_table = &tools;
    length -= static_cast<std::size_t>(nul - program) + 1;
    program = nul + 1;
  }
  if (length == 0) return 0;
  std::FILE* f = fmemopen(const_cast<std::uint8_t*>(program), length, "rb");
  if (f == nullptr) return 0;
  const CircularDesign design;
  const Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();
  try {
    app::PathReader reader(f, "fuzz", options);
    std::vector<app::PathPoint> chunk;
    long total = 0;
    while (reader.next(chunk, 512) && total < 2048) {
      std::vector<double> x, y, z;
      for (const app::PathPoint& p : chunk) {
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) std::abort();
        if (p.tool_length != 0.0) {  // G43's: the table's -Z of some tool
          bool found = false;
          for (const auto& [n, z] : tools.z_offset) found = found || p.tool_length == -z;
          if (!found) std::abort();
        }
        x.push_back(p.x);
        y.push_back(p.y);
        z.push_back(p.z);
      }
      total += static_cast<long>(chunk.size());
      UncertaintyBatch out;
      out.resize(x.size(), kPaperInputCount);
      if (paper_uncertainty_batch(design, U_x, PointsSoA{x, y, z}, out.view()) != Status::ok) std::abort();
      for (std::size_t k = 0; k < x.size(); ++k)
        if (!std::isfinite(out.largest[k]) || !std::isfinite(out.rods[0][k]) || !std::isfinite(out.covariance[5][k])) std::abort();
    }
  } catch (const app::UsageError&) {
  }
  std::fclose(f);
  return 0;
}
