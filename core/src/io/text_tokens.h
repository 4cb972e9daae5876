// Tokens of text mesh formats (OBJ, OFF, PLY headers and ASCII data), shared by their checks
// (mesh_file_checks.h). Each format decides for itself what a comment is: OBJ's '#' starts one,
// OpenMesh's OFF reader knows none ('#' is data), PLY has "comment" lines.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace tp::detail {

std::string_view as_text(std::span<const std::uint8_t> bytes);

// Whitespace-separated tokens of a line (blanks are " \t\r\f\v").
std::vector<std::string_view> tokens(std::string_view line);

// Calls `line_fn(line, line_number)` (1-based) for every '\n'-terminated line, until it returns
// false.
template <typename Fn>
void for_each_line(std::string_view text, Fn&& line_fn) {
  std::size_t line_number = 0;
  for (std::size_t begin = 0; begin < text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    if (!line_fn(text.substr(begin, end - begin), ++line_number)) return;
    begin = end + 1;
  }
}

// A token read in full as a decimal integer with an optional sign (at most 18 characters).
std::optional<std::int64_t> integer(std::string_view token);

// A token read in full as a number: an optional sign, then digits, point and exponent, or
// "inf" / "nan" (OpenMesh reads those too; the non-finite value is refused after reading,
// naming the vertex).
std::optional<double> number(std::string_view token);

}  // namespace tp::detail
