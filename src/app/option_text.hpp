#pragma once
/// \file
/// The text forms of the analyses' typed option values: what a front that reads text (the
/// command line) turns into the typed values of app/analyses.hpp, and how a result prints them
/// back. "X,Y,Z" becomes an `Eigen::Vector3d`, "machine" a `MeasurementFrame`, "mm" a
/// `LengthUnit`; the analyses never see the text. The Python module passes the typed values
/// itself (tuples, arrays, the names of the enums) and needs none of this.

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "io/measurements.hpp"
#include "tricept/calibration/measurement.hpp"

namespace tricept::app {

/// An instrument's registration: the rotation vector w [rad] and the translation t [mm] of
/// y = R(w) Q + t, as wx, wy, wz, tx, ty, tz.
using Registration = Eigen::Matrix<double, 6, 1>;

/// N numbers "A,B,..." in `names`' order; UsageError "COMMAND: FLAG: expected A,B,... [UNIT],
/// got 'TEXT'" for another count, and app::parse_numbers' words for an item that is not a
/// finite number ("COMMAND FLAG: B 'x' is not a number").
template <int N>
Eigen::Matrix<double, N, 1> numbers_from_text(const std::string& text, const std::array<const char*, N>& names,
                                              const char* unit, const std::string& command, const char* flag);

/// The numbers as "A,B,..." in their shortest exact form (app::exact_number): what a result
/// prints of a typed value the user gave as text ("5,-4,690" reads and prints alike).
std::string text_of_numbers(const double* values, int n);
template <class Derived>
std::string text_of(const Eigen::MatrixBase<Derived>& v) {
  const Eigen::Matrix<double, Eigen::Dynamic, 1> x = v;
  return text_of_numbers(x.data(), static_cast<int>(x.size()));
}

/// An option's list of numbers "N1,N2,..." (compensate's --temperatures), each finite; UsageError
/// "COMMAND: FLAG: 'ITEM' is not a number" (app::read_number's words), or for an empty list.
using NumberList = std::vector<double>;
NumberList number_list_from_text(const std::string& text, const std::string& command, const char* flag);

/// An option's list "KEY=VALUE[,KEY=VALUE...]" as (key, value) pairs in order: values numbers
/// (budget's --tighten, maps' --slice, report's --spec-230), or texts (report's --iso230-2 files).
/// The analysis checks the keys (an input's name, an axis, a figure) and the values' range.
using NamedNumbers = std::vector<std::pair<std::string, double>>;
using NamedTexts = std::vector<std::pair<std::string, std::string>>;
/// UsageError "COMMAND: FLAG: 'ITEM' is not KEY=VALUE (e.g. EXAMPLE)", or for a value that is not
/// a number "COMMAND: FLAG: KEY: 'V' is not a number" (app::read_number's rule).
NamedNumbers named_numbers_from_text(const std::string& text, const std::string& command, const char* flag, const char* example);
NamedTexts named_texts_from_text(const std::string& text, const std::string& command, const char* flag, const char* example);
/// "KEY=V" with the value in its shortest exact form: a pair as a message names it.
std::string text_of(const std::pair<std::string, double>& item);

/// A frame's name, "machine" or "instrument" (members::frames), and back; UsageError "FLAG:
/// TEXT not in {machine,instrument}" for another text.
const char* name_of(MeasurementFrame f);
MeasurementFrame frame_from_text(const std::string& text, const char* flag);

/// A length unit's name, "mm", "m" or "in" (members::points_units), and back.
const char* name_of(LengthUnit u);
LengthUnit length_unit_from_text(const std::string& text, const char* flag);

}  // namespace tricept::app
