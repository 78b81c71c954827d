// libFuzzer target: the toolpath readers of `tricept-unc path` (CSV and G-code; the first byte
// picks the format, the second the densifying), then the batch uncertainty of what they accept.
// Any crash, hang, leak, sanitizer report, exception other than UsageError, a non-finite point
// out of the reader, or a NaN out of the batch kernel is a finding.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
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
  std::FILE* f = fmemopen(const_cast<std::uint8_t*>(data + 2), size - 2, "rb");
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
