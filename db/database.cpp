// Opening, checking and migrating the physiod database.
#include "db/database.h"

#include <utility>

#include "db/schema.h"

namespace physiod::db {

int read_schema_version(sqlite3* db) {
  Statement has(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'schema_version'");
  has.step();
  if (has.column_int(0) == 0) return 0;
  Statement v(db, "SELECT coalesce(max(version), 0) FROM schema_version");
  v.step();
  return static_cast<int>(v.column_int(0));
}

namespace {

std::string run_check(sqlite3* db, CheckKind kind) {
  // (1): stop at the first complaint; the report carries one line.
  switch (kind) {
    case CheckKind::none:
      return "not checked";
    case CheckKind::quick: {
      Statement q(db, "PRAGMA quick_check(1)");
      return q.step() ? q.column_text(0) : "no answer";
    }
    case CheckKind::integrity: {
      Statement ic(db, "PRAGMA integrity_check(1)");
      return ic.step() ? ic.column_text(0) : "no answer";
    }
  }
  return "no answer";
}

const char* synchronous_pragma(Synchronous s) {
  switch (s) {
    case Synchronous::off:
      return "PRAGMA synchronous = OFF";
    case Synchronous::normal:
      return "PRAGMA synchronous = NORMAL";
    case Synchronous::full:
      return "PRAGMA synchronous = FULL";
  }
  return "PRAGMA synchronous = FULL";
}

}  // namespace

std::string check_integrity(const Database& db, CheckKind kind) { return run_check(db.handle(), kind); }

Database Database::open(const std::filesystem::path& path, const OpenOptions& options) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                                 options.vfs.empty() ? nullptr : options.vfs.c_str());
  if (rc != SQLITE_OK) {
    std::string msg = raw ? sqlite3_errmsg(raw) : sqlite3_errstr(rc);
    sqlite3_close(raw);
    throw DbError("cannot open database " + path.string() + ": " + msg, rc);
  }
  Database d(raw, path);
  sqlite3_busy_timeout(raw, 2000);
  sqlite3_extended_result_codes(raw, 1);

  // Read-only checks come first: a refused database must stay byte-for-byte as it was.
  int found = 0;
  try {
    found = read_schema_version(raw);
  } catch (const DbError& e) {
    throw DbError("database " + path.string() + " is not a readable SQLite database: " + e.what(),
                  e.sqlite_code());
  }
  if (found > latest_schema_version()) {
    throw DbError("database " + path.string() + " has schema version " + std::to_string(found) +
                  ", newer than this physiod knows (" + std::to_string(latest_schema_version()) +
                  "); refusing to open it: upgrade physiod or choose another --db");
  }
  d.report_.found_schema_version = found;
  d.report_.integrity = run_check(raw, options.check);

  {
    Statement wal(raw, "PRAGMA journal_mode = WAL");
    d.report_.journal_mode = wal.step() ? wal.column_text(0) : "";
  }
  d.exec("PRAGMA foreign_keys = ON");
  // FULL: a power cut is a gateway's likeliest fault (battery out, cable pulled); see
  // Synchronous in database.h for why NORMAL is not enough in WAL mode.
  d.exec(synchronous_pragma(options.synchronous));
  {
    Statement fk(raw, "PRAGMA foreign_keys");
    d.report_.foreign_keys = fk.step() && fk.column_int(0) == 1;
  }
  if (d.report_.journal_mode != "wal") {
    throw DbError("database " + path.string() + ": cannot switch to WAL journal (got '" +
                  d.report_.journal_mode + "')");
  }
  d.migrate();
  return d;
}

void Database::migrate() {
  exec("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL PRIMARY KEY, "
       "description TEXT NOT NULL, applied_utc TEXT NOT NULL)");
  for (const Migration& m : migrations()) {
    if (m.version <= report_.found_schema_version) continue;
    exec("BEGIN IMMEDIATE");
    try {
      exec(m.sql);
      prepare("INSERT INTO schema_version (version, description, applied_utc) "
              "VALUES (?, ?, strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))")
          .bind(1, std::int64_t{m.version})
          .bind(2, m.description)
          .run();
      exec("COMMIT");
    } catch (...) {
      sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }
  report_.schema_version = read_schema_version(db_);
}

void Database::exec(std::string_view sql) {
  char* err = nullptr;
  const std::string s(sql);
  const int rc = sqlite3_exec(db_, s.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = err ? err : sqlite3_errstr(rc);
    sqlite3_free(err);
    throw DbError("database " + path_.string() + ": " + msg, rc);
  }
}

Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), path_(std::move(other.path_)), report_(std::move(other.report_)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    sqlite3_close_v2(db_);
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
    report_ = std::move(other.report_);
  }
  return *this;
}

Database::~Database() { sqlite3_close_v2(db_); }

}  // namespace physiod::db
