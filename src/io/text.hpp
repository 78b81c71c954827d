#pragma once
/// \file
/// Strict reading of the text the user types: lists, numbers, names in any case.

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace tricept::app {

/// `s` with ASCII upper-case letters in lower case (column names, G-code words).
std::string lower_case(std::string s);

/// Splits an option's list at `separator` ("a,b,,c": four items, the third empty).
std::vector<std::string> split_list(const std::string& text, char separator = ',');

/// What reading a number found (`read_number`).
enum class NumberStatus { ok, empty, not_a_number, not_finite, out_of_range };

/// The one rule for every number the tool reads: the YAML config and design spec, CSV files,
/// G-code, arguments and option lists, design checkpoints. All of `text` must be a decimal
/// number: an optional sign (`+` or `-`), digits with an optional decimal point (`5`, `5.`,
/// `.5`), an optional exponent (`e` or `E`, optionally signed). Not numbers: an empty text, space
/// anywhere (callers that allow padding, CSV fields and G-code words, strip it first), hex
/// (`0x1p3`), digit separators, `1e` without its digits, `inf`, `infinity` and `nan`
/// (`not_finite`). A value beyond the range of a double (above about 1.8e308, or not zero but
/// below its smallest, about 4.9e-324, so that it would read as 0) is `out_of_range`.
/// Stores the value in `value` only when the status is `ok`.
NumberStatus read_number(std::string_view text, double& value);

/// The status in words, for a message that goes on "... 'TEXT' is " + number_problem(s):
/// "empty", "not a number", "not a finite number", "out of the range of a double".
const char* number_problem(NumberStatus s);

/// Parses N numbers strictly (whole string, finite). Throws UsageError naming the command, the
/// argument and why.
template <std::size_t N>
std::array<double, N> parse_numbers(const std::vector<std::string>& args, const std::array<const char*, N>& names,
                                    const std::string& command);

}  // namespace tricept::app
