#include "armrehab/server/static_files.hpp"

#include <system_error>
#include <vector>

#include "armrehab/server/url.hpp"

namespace armrehab::server {
namespace {

namespace fs = std::filesystem;

// True if p is root or inside it; both canonical.
bool inside(const fs::path& root, const fs::path& p) {
  auto r = root.begin();
  auto q = p.begin();
  for (; r != root.end(); ++r, ++q) {
    if (q == p.end() || *r != *q) return false;
  }
  return true;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

}  // namespace

std::string mime_type(std::string_view file_name) {
  const std::size_t dot = file_name.rfind('.');
  const std::string ext = dot == std::string_view::npos ? std::string() : lower(file_name.substr(dot + 1));
  struct Entry {
    const char* ext;
    const char* type;
  };
  static constexpr Entry kTypes[] = {
      {"html", "text/html; charset=utf-8"},    {"htm", "text/html; charset=utf-8"},
      {"js", "text/javascript; charset=utf-8"}, {"mjs", "text/javascript; charset=utf-8"},
      {"cjs", "text/javascript; charset=utf-8"}, {"css", "text/css; charset=utf-8"},
      {"json", "application/json"},            {"map", "application/json"},
      {"txt", "text/plain; charset=utf-8"},    {"md", "text/markdown; charset=utf-8"},
      {"csv", "text/csv; charset=utf-8"},      {"xml", "application/xml"},
      {"svg", "image/svg+xml"},                {"png", "image/png"},
      {"jpg", "image/jpeg"},                   {"jpeg", "image/jpeg"},
      {"gif", "image/gif"},                    {"webp", "image/webp"},
      {"ico", "image/x-icon"},                 {"wasm", "application/wasm"},
      {"woff", "font/woff"},                   {"woff2", "font/woff2"},
      {"ttf", "font/ttf"},                     {"otf", "font/otf"},
      {"pdf", "application/pdf"},              {"stl", "model/stl"},
      {"obj", "model/obj"},                    {"glb", "model/gltf-binary"},
      {"gltf", "model/gltf+json"},
  };
  for (const Entry& e : kTypes) {
    if (ext == e.ext) return e.type;
  }
  return "application/octet-stream";
}

StaticLookup resolve_static(const fs::path& root, std::string_view url_path) {
  StaticLookup out;
  if (url_path.empty() || url_path.front() != '/') {
    out.status = 400;
    return out;
  }
  const std::optional<std::string> decoded = percent_decode(url_path, false);
  if (!decoded || decoded->find('\\') != std::string::npos) {
    out.status = 400;
    return out;
  }
  // Segments: no "." or "..", no hidden names; empty ones (from "//") are skipped.
  std::vector<std::string> segments;
  std::size_t start = 1;
  while (start <= decoded->size()) {
    const std::size_t slash = decoded->find('/', start);
    const std::string seg = decoded->substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (seg == "." || seg == "..") {
      out.status = 400;
      return out;
    }
    if (!seg.empty() && seg.front() == '.') return out;  // 404
    if (!seg.empty()) segments.push_back(seg);
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return out;
  fs::path p = base;
  for (const std::string& s : segments) p /= s;
  if (decoded->back() == '/') p /= "index.html";
  // The canonical target (links resolved) must stay under the canonical root.
  fs::path real = fs::canonical(p, ec);
  if (ec) return out;  // missing
  if (!inside(base, real)) {
    out.status = 403;
    return out;
  }
  if (fs::is_directory(real, ec)) {
    // A directory without the trailing '/': redirect, so that relative links resolve inside it.
    if (decoded->back() != '/') {
      out.status = 301;
      return out;
    }
    real = fs::canonical(real / "index.html", ec);
    if (ec) return out;
    if (!inside(base, real)) {
      out.status = 403;
      return out;
    }
  }
  if (!fs::is_regular_file(real, ec)) return out;
  out.status = 200;
  out.file = real;
  out.mime = mime_type(real.filename().string());
  return out;
}

}  // namespace armrehab::server
