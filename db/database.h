// The physiod SQLite database: one connection, opened in WAL mode with foreign keys on,
// synchronous=FULL, checked (integrity_check, quick_check or not at all: OpenOptions) and
// migrated to the newest schema at open.
// A database written by a newer physiod (schema version above ours) is refused
// before anything is written to it.
#pragma once

#include <sqlite3.h>

#include <filesystem>
#include <string>
#include <string_view>

#include "db/statement.h"

namespace physiod::db {

// How thoroughly the file is checked (https://sqlite.org/pragma.html#pragma_integrity_check).
// quick_check skips the index-content cross-checks: O(N) instead of O(N log N), so it is
// the one to run on a large database while the daemon is already serving.
enum class CheckKind { none, quick, integrity };

// PRAGMA synchronous (https://sqlite.org/pragma.html#pragma_synchronous). full is the
// default and the only one the daemon uses: in WAL mode, normal syncs the WAL only at a
// checkpoint, so a power cut loses every commit since the last one
// (https://sqlite.org/wal.html#performance_considerations). off and normal exist for
// the benchmark's comparison and for the test that proves the power-cut shim bites.
enum class Synchronous { off, normal, full };

struct OpenOptions {
  CheckKind check = CheckKind::integrity;
  Synchronous synchronous = Synchronous::full;
  std::string vfs;  // SQLite VFS name; empty: the default ("unix")
};

// What open() found and did; reported by the health endpoint.
struct OpenReport {
  int schema_version = 0;        // after migration
  int found_schema_version = 0;  // before migration (0: new database)
  std::string journal_mode;      // "wal"
  bool foreign_keys = false;
  std::string integrity;         // "ok", SQLite's first complaint, or "not checked"
};

class Database {
 public:
  // Opens (creating if missing) and migrates. Throws DbError with a clear message.
  static Database open(const std::filesystem::path& path) { return open(path, OpenOptions{}); }
  static Database open(const std::filesystem::path& path, const OpenOptions& options);

  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  sqlite3* handle() const { return db_; }
  const std::filesystem::path& path() const { return path_; }
  const OpenReport& report() const { return report_; }

  void exec(std::string_view sql);
  Statement prepare(std::string_view sql) const { return Statement(db_, sql); }

 private:
  Database(sqlite3* db, std::filesystem::path path) : db_(db), path_(std::move(path)) {}
  void migrate();

  sqlite3* db_ = nullptr;
  std::filesystem::path path_;
  OpenReport report_;
};

// Runs quick_check or integrity_check; "ok" or SQLite's first complaint ("not checked"
// for CheckKind::none). Read-only; throws DbError if the file cannot be read at all.
std::string check_integrity(const Database& db, CheckKind kind);

// Reads the schema version without changing the file (0 when there is no schema_version table).
int read_schema_version(sqlite3* db);

}  // namespace physiod::db
