#pragma once
// Private helpers of the report layer: number and CSV formatting, file writing.

#include <string>
#include <string_view>

namespace armrehab::report::detail {

// The shortest text that reads back (strtod) to exactly v; NaN, Inf and -Inf as such.
std::string format_number(double v);

// A CSV field (RFC 4180): quoted, with doubled quotes, when it holds a comma, quote or newline.
std::string csv_field(std::string_view text);

// &, <, >, " and ' escaped for HTML text and attribute values.
std::string html_escape(std::string_view text);

// Writes text to path, replacing it; throws std::runtime_error naming the path on failure.
void write_file(const std::string& path, const std::string& text);

}  // namespace armrehab::report::detail
