// State paths (see state_paths.h).
#include "daemon/state_paths.h"

#include <cstdlib>
#include <string>

#include "daemon/token_file.h"

namespace physiod::daemon {
namespace fs = std::filesystem;

fs::path database_path(const Config& c) {
  if (!c.database.empty()) return c.database;
  if (const char* dir = std::getenv("STATE_DIRECTORY"); dir && *dir) {
    // systemd may pass several colon-separated folders; the first is ours.
    std::string first(dir);
    return fs::path(first.substr(0, first.find(':'))) / "physiod.db";
  }
  return fs::path("state") / "physiod.db";
}

fs::path token_path_for_database(const fs::path& database) { return database.parent_path() / kTokenFileName; }

}  // namespace physiod::daemon
