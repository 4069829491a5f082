#pragma once
// Static files under a root directory (the web app, the reports): a request path to a file and
// its MIME type, refusing anything that would leave the root.
//
// Refused: a malformed percent-escape, a NUL byte or a backslash, and any "." or ".." segment
// (400); a segment starting with '.' (hidden files, 404); a path whose canonical form (symbolic
// links resolved) is outside the root's (403). A path ending in '/' names its index.html; a
// directory named without the trailing '/' gives 301 (the caller redirects to path + "/").

#include <filesystem>
#include <string>
#include <string_view>

namespace armrehab::server {

struct StaticLookup {
  int status = 404;            // 200, 301, 400, 403 or 404
  std::filesystem::path file;  // when 200: the canonical path of a regular file
  std::string mime;            // when 200
};

// url_path: the request path after the route's prefix, starting with '/', still percent-encoded.
StaticLookup resolve_static(const std::filesystem::path& root, std::string_view url_path);

// The MIME type for a file name's extension (case-insensitive), with "; charset=utf-8" for text;
// application/octet-stream if unknown.
std::string mime_type(std::string_view file_name);

}  // namespace armrehab::server
