// The physiod SQLite database: one connection, opened in WAL mode with foreign keys on,
// checked for integrity and migrated to the newest schema at open.
// A database written by a newer physiod (schema version above ours) is refused
// before anything is written to it.
#pragma once

#include <sqlite3.h>

#include <filesystem>
#include <string>
#include <string_view>

#include "db/statement.h"

namespace physiod::db {

// What open() found and did; reported by the health endpoint.
struct OpenReport {
  int schema_version = 0;        // after migration
  int found_schema_version = 0;  // before migration (0: new database)
  std::string journal_mode;      // "wal"
  bool foreign_keys = false;
  std::string integrity;         // "ok", or SQLite's first complaint
};

class Database {
 public:
  // Opens (creating if missing) and migrates. Throws DbError with a clear message.
  static Database open(const std::filesystem::path& path);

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

// Reads the schema version without changing the file (0 when there is no schema_version table).
int read_schema_version(sqlite3* db);

}  // namespace physiod::db
