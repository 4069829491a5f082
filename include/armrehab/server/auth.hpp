#pragma once
// Access tokens of the dashboard server (docs/security.md). A token is generated at start from
// /dev/urandom or read from a file; every WebSocket upgrade and every /api and /reports request
// must present it, as the `token` query parameter or an `Authorization: Bearer` header (HTTP GETs
// may also carry the HttpOnly cookie the server sets after one authenticated request). Tokens are
// compared in time that does not depend on where they differ.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace armrehab::server {

inline constexpr std::size_t kMinTokenBytes = 16;
inline constexpr std::size_t kMaxTokenBytes = 256;
inline constexpr const char* kTokenCookie = "armrehab_token";

// `bytes` random bytes from /dev/urandom, hex-encoded (2 * bytes characters). Throws
// std::runtime_error if /dev/urandom cannot be read or bytes < kMinTokenBytes / 2.
std::string generate_token(std::size_t bytes = 32);

// kMinTokenBytes .. kMaxTokenBytes characters of [A-Za-z0-9._~-] (safe in a URL unescaped).
bool valid_token(std::string_view token);

// True iff given == expected. The time taken depends on expected.size() only.
bool tokens_equal(std::string_view expected, std::string_view given);

// "Bearer <token>" (scheme case-insensitive, one or more spaces) -> token.
std::optional<std::string> token_from_authorization(std::string_view header);
// The `token` query parameter of a request target.
std::optional<std::string> token_from_target(std::string_view target);
// The kTokenCookie value of a Cookie header.
std::optional<std::string> token_from_cookie(std::string_view header);

// Reads the token from the first line of a file, without surrounding white space. Throws
// std::runtime_error naming the path if the file cannot be read, is readable by group or others
// (chmod 600 it), or holds no valid token.
std::string read_token_file(const std::string& path);

}  // namespace armrehab::server
