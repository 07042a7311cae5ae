// Where physiod keeps its state: the database, and the API token next to it. The state
// folder is the database's folder, so that one setting moves both: under systemd
// $STATE_DIRECTORY (/var/lib/physiod, the unit's StateDirectory=), for scripts/run
// ./state, for a test its temporary folder (--db TMP/x.db). physio finds the token the
// same way from --db or --state-dir.
#pragma once

#include <filesystem>

#include "daemon/config.h"

namespace physiod::daemon {

// The installed daemon's state folder (systemd/physiod.service: StateDirectory=physiod),
// physio's default when it is told none.
inline constexpr const char* kInstalledStateFolder = "/var/lib/physiod";

// Config::database; empty: $STATE_DIRECTORY/physiod.db (its first folder), else
// ./state/physiod.db.
std::filesystem::path database_path(const Config& config);

// The token file of the state folder the database `database` is in.
std::filesystem::path token_path_for_database(const std::filesystem::path& database);

}  // namespace physiod::daemon
