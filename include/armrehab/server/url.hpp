#pragma once
// Request targets: path and query, percent-decoding, query parameters (RFC 3986). Pure functions.

#include <optional>
#include <string>
#include <string_view>

namespace armrehab::server {

struct Target {
  std::string_view path;   // up to '?' (or '#'), still encoded
  std::string_view query;  // after '?', up to '#', still encoded
};
Target split_target(std::string_view target);

// %XX -> byte; with plus_is_space (query strings) '+' -> ' '. nullopt on a malformed escape or an
// escaped NUL byte.
std::optional<std::string> percent_decode(std::string_view s, bool plus_is_space);

// The decoded value of the first `name=value` pair of a query string; nullopt if absent or
// malformed.
std::optional<std::string> query_param(std::string_view query, std::string_view name);

}  // namespace armrehab::server
