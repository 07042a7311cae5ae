// A copy of a physiod database while physiod writes it: SQLite's online backup
// (https://sqlite.org/backup.html) on a connection of its own. The whole file is copied in
// one step, inside one read transaction: in WAL mode the reader never blocks the daemon's
// writer, and a copy made in small steps would restart at every commit the writer makes
// (once a second), never to finish. The copy is the database as of one commit: every row
// committed before the backup began is in it, none half. It goes to a temporary file
// beside the destination, is checked (PRAGMA integrity_check), fsync'd and renamed over
// the destination (whose old -wal and -shm files go first: they belong to the old file),
// so a failure leaves no partial file. The source is never written.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace physiod::db {

struct BackupSummary {
  bool ok = false;
  std::string message;  // what went wrong, naming the file; or what was copied
  std::int64_t pages = 0, page_size = 0;
  std::string integrity;  // of the copy: "ok" or SQLite's first complaint
};

BackupSummary backup_database(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace physiod::db
