#include "io/text.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>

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
  // Plain decimals of at most 15 digits ("685.1234", "-0.5", "5."): the digits as an integer m <
  // 10^15 and the k after the point, both exact in a double, so m / 10^k is the correctly rounded
  // value (Clinger's fast path), the bits std::from_chars gives, in a fraction of its time (a
  // toolpath's millions of coordinates). Anything else (an exponent, more digits): from_chars.
  {
    static constexpr double kPow10[16] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
    std::uint64_t m = 0;
    int count = 0, after = -1;  // digits read; digits after the point (-1: no point yet)
    const char* c = digits;
    for (; c != last && count <= 15; ++c) {
      if (*c >= '0' && *c <= '9') {
        m = 10 * m + static_cast<std::uint64_t>(*c - '0');
        ++count;
        if (after >= 0) ++after;
      } else if (*c == '.' && after < 0) {
        after = 0;
      } else {
        break;
      }
    }
    if (c == last && count > 0 && count <= 15) {
      const double magnitude = after > 0 ? static_cast<double>(m) / kPow10[after] : static_cast<double>(m);
      value = digits != first ? -magnitude : magnitude;
      return NumberStatus::ok;
    }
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
