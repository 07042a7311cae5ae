// Safe lookup of dashboard files under one root folder.
// Refused: ".." segments (also when percent-encoded), empty segments ("//etc"),
// backslashes, and any path whose canonical form (symlinks resolved) leaves the root.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace physiod::api {

enum class FileLookup { ok, not_found, forbidden };

struct StaticFile {
  FileLookup status = FileLookup::not_found;
  std::filesystem::path path;   // canonical, when ok
  std::string content_type;
};

class StaticFiles {
 public:
  // root need not exist; then every lookup is not_found.
  explicit StaticFiles(const std::filesystem::path& root);

  // decoded_path: the decoded URL path, starting with '/'. "/" and folders map to index.html.
  StaticFile lookup(std::string_view decoded_path) const;
  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;  // canonical
};

// Content type by file extension; "application/octet-stream" when unknown.
std::string_view content_type_for(const std::filesystem::path& p);

}  // namespace physiod::api
