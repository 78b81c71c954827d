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

template <std::size_t N>
std::array<double, N> parse_numbers(const std::vector<std::string>& args, const std::array<const char*, N>& names,
                                    const std::string& command) {
  if (args.size() != N) throw UsageError(command + ": expected " + std::to_string(N) + " numbers");
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    const std::string& s = args[i];
    const char* first = s.data();
    const char* last = s.data() + s.size();
    if (first != last && *first == '+') ++first;
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec == std::errc() && ptr == last && !std::isfinite(v))
      throw UsageError(command + ": " + names[i] + " '" + s + "' is not a finite number");
    if (ec == std::errc::result_out_of_range)
      throw UsageError(command + ": " + names[i] + " '" + s + "' is out of the range of a double");
    if (ec != std::errc() || ptr != last || s.empty())
      throw UsageError(command + ": " + names[i] + " '" + s + "' is not a number");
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
