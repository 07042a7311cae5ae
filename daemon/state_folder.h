// The state folder (state_paths.h: the database's folder, with the API token beside it)
// made ready before physiod opens anything in it: created when missing, and checked
// writable by the user physiod runs as, so that a deployment mistake is one line that
// names the folder, its owner and mode, the user, and what fixes it, rather than an
// SQLite or token error further on.
#pragma once

#include <filesystem>
#include <string>

namespace physiod::daemon {

// Empty when `folder` exists (or was created) and this process may create files in it;
// else the reason, one line.
std::string prepare_state_folder(const std::filesystem::path& folder);

}  // namespace physiod::daemon
