#include "io/text.hpp"

#include <charconv>
#include <cmath>

#include "io/errors.hpp"

namespace tricept::app {
std::string lower_case(std::string s) {
  for (char& c : s) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return s;
}

std::vector<std::string> split_list(const std::string& text, char separator) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(separator, start);
    items.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return items;
    start = end + 1;
  }
}

NumberStatus read_number(std::string_view text, double& value) {
  if (text.empty()) return NumberStatus::empty;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') {
    ++first;  // from_chars takes no '+'; "+-5" and "+" alone stay refused below
    if (first == last || *first == '-' || *first == '+') return NumberStatus::not_a_number;
  }
  // from_chars would read inf, infinity and nan (any case): refuse them by name, not by value.
  const char* digits = first != last && *first == '-' ? first + 1 : first;
  if (digits == last || !((*digits >= '0' && *digits <= '9') || *digits == '.')) {
    const std::string word = lower_case(std::string(digits, last));
    return word == "inf" || word == "infinity" || word == "nan" || word.rfind("nan(", 0) == 0 ? NumberStatus::not_finite
                                                                                                : NumberStatus::not_a_number;
  }
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (ec == std::errc::result_out_of_range && ptr == last) return NumberStatus::out_of_range;
  if (ec != std::errc() || ptr != last) return NumberStatus::not_a_number;
  if (!std::isfinite(v)) return NumberStatus::out_of_range;
  value = v;
  return NumberStatus::ok;
}

const char* number_problem(NumberStatus s) {
  switch (s) {
    case NumberStatus::ok: return "a number";
    case NumberStatus::empty: return "empty";
    case NumberStatus::not_a_number: return "not a number";
    case NumberStatus::not_finite: return "not a finite number";
    case NumberStatus::out_of_range: return "out of the range of a double";
  }
  return "not a number";
}

template <std::size_t N>
std::array<double, N> parse_numbers(const std::vector<std::string>& args, const std::array<const char*, N>& names,
                                    const std::string& command) {
  if (args.size() != N) throw UsageError(command + ": expected " + std::to_string(N) + " numbers");
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    const std::string& s = args[i];
    double v = 0.0;
    const NumberStatus st = read_number(s, v);
    if (st != NumberStatus::ok) throw UsageError(command + ": " + names[i] + " '" + s + "' is " + number_problem(st));
    out[i] = v;
  }
  return out;
}
template std::array<double, 1> parse_numbers<1>(const std::vector<std::string>&, const std::array<const char*, 1>&,
                                                const std::string&);
template std::array<double, 2> parse_numbers<2>(const std::vector<std::string>&, const std::array<const char*, 2>&,
                                                const std::string&);
template std::array<double, 3> parse_numbers<3>(const std::vector<std::string>&, const std::array<const char*, 3>&,
                                                const std::string&);
template std::array<double, 6> parse_numbers<6>(const std::vector<std::string>&, const std::array<const char*, 6>&,
                                                const std::string&);

}  // namespace tricept::app
