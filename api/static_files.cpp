// Static file lookup with path-traversal defence.
#include "api/static_files.h"

#include <algorithm>
#include <array>
#include <utility>

namespace physiod::api {
namespace fs = std::filesystem;

std::string_view content_type_for(const fs::path& p) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 14> kTypes{{
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".json", "application/json"},
      {".webmanifest", "application/manifest+json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".csv", "text/csv; charset=utf-8"},
      {".woff2", "font/woff2"},
      {".map", "application/json"},
  }};
  const std::string ext = p.extension().string();
  for (const auto& [e, type] : kTypes) {
    if (e == ext) return type;
  }
  return "application/octet-stream";
}

StaticFiles::StaticFiles(const fs::path& root) {
  std::error_code ec;
  root_ = fs::weakly_canonical(fs::absolute(root, ec), ec);
}

StaticFile StaticFiles::lookup(std::string_view decoded_path) const {
  StaticFile out;
  if (decoded_path.empty() || decoded_path.front() != '/') {
    out.status = FileLookup::forbidden;
    return out;
  }
  fs::path rel;
  std::string_view rest = decoded_path.substr(1);
  while (!rest.empty()) {
    const auto slash = rest.find('/');
    const std::string_view seg = rest.substr(0, slash);
    const bool last = slash == std::string_view::npos;
    // An empty segment is only allowed as a trailing slash ("/dir/").
    if ((seg.empty() && !last) || seg == ".." || seg == "." ||
        seg.find('\\') != std::string_view::npos || seg.find('\0') != std::string_view::npos) {
      out.status = FileLookup::forbidden;
      return out;
    }
    if (!seg.empty()) rel /= fs::path(seg);
    if (last) break;
    rest = rest.substr(slash + 1);
  }

  std::error_code ec;
  fs::path candidate = root_ / rel;
  if (fs::is_directory(candidate, ec)) candidate /= "index.html";
  const fs::path real = fs::canonical(candidate, ec);
  if (ec) return out;  // not_found
  // The resolved file must stay inside the root (defeats symlinks pointing out).
  const auto [root_end, _] = std::mismatch(root_.begin(), root_.end(), real.begin(), real.end());
  if (root_end != root_.end()) {
    out.status = FileLookup::forbidden;
    return out;
  }
  if (!fs::is_regular_file(real, ec)) return out;
  out.status = FileLookup::ok;
  out.path = real;
  out.content_type = std::string(content_type_for(real));
  return out;
}

}  // namespace physiod::api
