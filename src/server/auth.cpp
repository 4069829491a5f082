#include "armrehab/server/auth.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "armrehab/server/url.hpp"

namespace armrehab::server {
namespace {

bool token_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '~' || c == '-';
}

char lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

std::string_view trim(std::string_view s) {
  const char* ws = " \t\r\n";
  const std::size_t b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  const std::size_t e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

}  // namespace

std::string generate_token(std::size_t bytes) {
  if (bytes < kMinTokenBytes / 2) {
    throw std::runtime_error("token: at least " + std::to_string(kMinTokenBytes / 2) + " random bytes needed");
  }
  std::vector<unsigned char> raw(bytes);
  std::FILE* f = std::fopen("/dev/urandom", "rb");
  if (!f) throw std::runtime_error("token: cannot open /dev/urandom");
  const std::size_t got = std::fread(raw.data(), 1, raw.size(), f);
  std::fclose(f);
  if (got != raw.size()) throw std::runtime_error("token: short read from /dev/urandom");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * bytes);
  for (unsigned char b : raw) {
    out += kHex[b >> 4];
    out += kHex[b & 15];
  }
  return out;
}

bool valid_token(std::string_view token) {
  if (token.size() < kMinTokenBytes || token.size() > kMaxTokenBytes) return false;
  for (char c : token) {
    if (!token_char(c)) return false;
  }
  return true;
}

bool tokens_equal(std::string_view expected, std::string_view given) {
  // Every byte of expected is compared, whatever given holds; no early exit on a difference.
  unsigned diff = expected.size() == given.size() ? 0U : 1U;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const unsigned char g = i < given.size() ? static_cast<unsigned char>(given[i]) : 0;
    diff |= static_cast<unsigned>(static_cast<unsigned char>(expected[i]) ^ g);
  }
  // Keep the compiler from turning the loop into an early-exit comparison.
  volatile unsigned sink = diff;
  return sink == 0U && !expected.empty();
}

std::optional<std::string> token_from_authorization(std::string_view header) {
  header = trim(header);
  constexpr std::string_view kScheme = "bearer";
  if (header.size() <= kScheme.size()) return std::nullopt;
  for (std::size_t i = 0; i < kScheme.size(); ++i) {
    if (lower(header[i]) != kScheme[i]) return std::nullopt;
  }
  if (header[kScheme.size()] != ' ') return std::nullopt;
  const std::string_view token = trim(header.substr(kScheme.size()));
  if (token.empty()) return std::nullopt;
  return std::string(token);
}

std::optional<std::string> token_from_target(std::string_view target) {
  return query_param(split_target(target).query, "token");
}

std::optional<std::string> token_from_cookie(std::string_view header) {
  const std::string_view name = kTokenCookie;
  while (!header.empty()) {
    const std::size_t semi = header.find(';');
    const std::string_view pair = trim(header.substr(0, semi));
    const std::size_t eq = pair.find('=');
    if (eq != std::string_view::npos && pair.substr(0, eq) == name) {
      return std::string(pair.substr(eq + 1));
    }
    if (semi == std::string_view::npos) break;
    header = header.substr(semi + 1);
  }
  return std::nullopt;
}

std::string read_token_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw std::runtime_error("--token-file " + path + ": no such file");
  if (!S_ISREG(st.st_mode)) throw std::runtime_error("--token-file " + path + ": not a regular file");
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw std::runtime_error("--token-file " + path + ": readable by group or others (mode " + mode +
                             "); chmod 600 it");
  }
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) throw std::runtime_error("--token-file " + path + ": cannot read a line");
  const std::string_view token = trim(line);
  if (!valid_token(token)) {
    throw std::runtime_error("--token-file " + path + ": the token must have " +
                             std::to_string(kMinTokenBytes) + " to " + std::to_string(kMaxTokenBytes) +
                             " characters of A-Z a-z 0-9 . _ ~ -, got " + std::to_string(token.size()) +
                             " characters");
  }
  return std::string(token);
}

}  // namespace armrehab::server
