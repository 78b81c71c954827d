#pragma once
/// \file
/// Strict reading of the text the user types: lists, numbers, names in any case.

#include <array>
#include <string>
#include <vector>

namespace tricept::app {

/// `s` with ASCII upper-case letters in lower case (column names, G-code words).
std::string lower_case(std::string s);

/// Splits an option's list at `separator` ("a,b,,c": four items, the third empty).
std::vector<std::string> split_list(const std::string& text, char separator = ',');

/// Parses N numbers strictly (whole string, finite). Throws UsageError naming the command, the
/// argument and why.
template <std::size_t N>
std::array<double, N> parse_numbers(const std::vector<std::string>& args, const std::array<const char*, N>& names,
                                    const std::string& command);

}  // namespace tricept::app
