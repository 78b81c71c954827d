#pragma once
/// \file
/// The measured tests of the acceptance analyses, from their CSV tables (io/measurements.hpp's
/// reader): ISO 9283 cycles (`iso9283 --evaluate`) and ISO 230-2 deviations (`iso230-2
/// --evaluate`). Each throws UsageError, one line "FILE:LINE: what" or "FILE: what", for a table
/// that is not a complete test; what it returns is one (fuzz/fuzz_acceptance.cpp checks it).

#include <array>
#include <map>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "io/measurements.hpp"
#include "tricept/acceptance/iso230_2.hpp"
#include "tricept/acceptance/iso9283.hpp"

namespace tricept::app {

/// ISO 9283 cycles: per pose (P1-P5) cycle -> measured position [mm]; every pose in the same
/// cycles, at least 2. Columns pose (P1-P5 or 1-5), cycle (a whole number >= 0), x, y, z.
struct Iso9283Cycles {
  std::array<std::map<long, Eigen::Vector3d>, kIsoPoses> at;
  /// The commanded points of the file's optional columns cx, cy, cz [mm] (every row of a pose
  /// the same, within 1e-6 mm): the test's own poses, which may lie on another cube.
  std::optional<std::array<Eigen::Vector3d, kIsoPoses>> commanded;
  std::string source;
};
/// `unit_mm`: the file's length unit in mm (1 for mm, 1000 for m, 25.4 for in).
Iso9283Cycles iso9283_cycles_from_csv(const CsvTable& t, double unit_mm = 1.0);

/// ISO 230-2 deviations: targets 1..m, each approached in the same cycles (at least 2) in both
/// directions; `d` in the order of Iso230Deviations (target by target, cycles ascending). Columns
/// target (1..m), cycle, direction (+ or -, up or down, positive or negative), deviation [mm].
struct Iso230Measured {
  Iso230Deviations d;
  std::string source;
};
Iso230Measured iso230_deviations_from_csv(const CsvTable& t);

}  // namespace tricept::app
