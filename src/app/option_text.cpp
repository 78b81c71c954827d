// The text forms of the typed option values (app/option_text.hpp).
#include "app/option_text.hpp"

#include "app/analyses.hpp"
#include "app/options.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/text.hpp"

namespace tricept::app {

template <int N>
Eigen::Matrix<double, N, 1> numbers_from_text(const std::string& text, const std::array<const char*, N>& names,
                                              const char* unit, const std::string& command, const char* flag) {
  const std::vector<std::string> parts = split_list(text);
  if (parts.size() != static_cast<std::size_t>(N)) {
    std::string list;
    for (const char* n : names) list += (list.empty() ? "" : ",") + std::string(n);
    throw UsageError(command + ": " + flag + ": expected " + list + " [" + unit + "], got '" + text + "'");
  }
  const auto v = parse_numbers<static_cast<std::size_t>(N)>(parts, names, command + " " + flag);
  Eigen::Matrix<double, N, 1> out;
  for (int k = 0; k < N; ++k) out[k] = v[static_cast<std::size_t>(k)];
  return out;
}
template Eigen::Matrix<double, 2, 1> numbers_from_text<2>(const std::string&, const std::array<const char*, 2>&, const char*,
                                                           const std::string&, const char*);
template Eigen::Matrix<double, 3, 1> numbers_from_text<3>(const std::string&, const std::array<const char*, 3>&, const char*,
                                                           const std::string&, const char*);
template Eigen::Matrix<double, 6, 1> numbers_from_text<6>(const std::string&, const std::array<const char*, 6>&, const char*,
                                                           const std::string&, const char*);

std::string text_of_numbers(const double* values, int n) {
  std::string s;
  for (int k = 0; k < n; ++k) s += (k ? "," : "") + exact_number(values[k]);
  return s;
}

NamedTexts named_texts_from_text(const std::string& text, const std::string& command, const char* flag, const char* example) {
  return key_value_list(text, command + ": " + flag, example);
}

NumberList number_list_from_text(const std::string& text, const std::string& command, const char* flag) {
  NumberList out;
  for (const std::string& item : split_list(text)) {
    double v = 0.0;
    if (const NumberStatus st = read_number(item, v); st != NumberStatus::ok)
      throw UsageError(command + ": " + flag + ": '" + item + "' is " + number_problem(st));
    out.push_back(v);
  }
  if (out.empty()) throw UsageError(command + ": " + flag + ": expected numbers N1,N2,..., got '" + text + "'");
  return out;
}

NamedNumbers named_numbers_from_text(const std::string& text, const std::string& command, const char* flag, const char* example) {
  NamedNumbers out;
  for (const auto& [key, value] : named_texts_from_text(text, command, flag, example)) {
    double v = 0.0;
    const NumberStatus st = read_number(value, v);
    if (st != NumberStatus::ok)
      throw UsageError(command + ": " + flag + ": " + key + ": '" + value + "' is " + number_problem(st));
    out.emplace_back(key, v);
  }
  return out;
}

std::string text_of(const std::pair<std::string, double>& item) { return item.first + "=" + exact_number(item.second); }

const char* name_of(MeasurementFrame f) { return f == MeasurementFrame::instrument ? "instrument" : "machine"; }

MeasurementFrame frame_from_text(const std::string& text, const char* flag) {
  check_member(flag, text, members::frames);
  return text == "instrument" ? MeasurementFrame::instrument : MeasurementFrame::machine;
}

const char* name_of(LengthUnit u) {
  switch (u) {
    case LengthUnit::m: return "m";
    case LengthUnit::in: return "in";
    case LengthUnit::um: return "um";
    case LengthUnit::mm: break;
  }
  return "mm";
}

LengthUnit length_unit_from_text(const std::string& text, const char* flag) {
  check_member(flag, text, members::points_units);
  for (LengthUnit u : kLengthUnits)
    if (text == name_of(u)) return u;
  return LengthUnit::mm;
}

}  // namespace tricept::app
