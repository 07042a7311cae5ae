// The online backup of a database file (see backup.h).
#include "db/backup.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <thread>

namespace physiod::db {
namespace {

namespace fs = std::filesystem;

// Retries of a step the writer holds up (SQLITE_BUSY while it takes its write lock for a
// checkpoint, SQLITE_LOCKED): 10 ms each, 5 s in all, far beyond one commit (~ms).
constexpr auto kRetryWait = std::chrono::milliseconds(10);
constexpr int kRetries = 500;

struct Connection {
  sqlite3* db = nullptr;
  ~Connection() { sqlite3_close_v2(db); }
};

std::string sqlite_error(sqlite3* db, int rc) { return db ? sqlite3_errmsg(db) : sqlite3_errstr(rc); }

bool fsync_path(const fs::path& p, int flags) {
  const int fd = ::open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

BackupSummary backup_database(const fs::path& from, const fs::path& to) {
  BackupSummary out;
  std::error_code ec;
  if (!fs::is_regular_file(from, ec)) {
    out.message = "no database file " + from.string();
    return out;
  }
  if (fs::exists(to, ec) && !fs::is_regular_file(to, ec)) {
    out.message = to.string() + " is not a regular file: a backup is a database file";
    return out;
  }
  const fs::path partial = to.string() + ".partial-" + std::to_string(::getpid());
  const auto fail = [&](std::string m) {
    fs::remove(partial, ec);
    out.message = std::move(m);
    return out;
  };
  {
    Connection src, dst;
    // Read-write without create: a WAL database's reader maps the -shm file, which needs
    // write access; nothing is written to the file itself.
    int rc = sqlite3_open_v2(from.c_str(), &src.db, SQLITE_OPEN_READWRITE, nullptr);
    if (rc != SQLITE_OK) return fail("cannot open " + from.string() + ": " + sqlite_error(src.db, rc));
    sqlite3_busy_timeout(src.db, 5000);
    rc = sqlite3_open_v2(partial.c_str(), &dst.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
    if (rc != SQLITE_OK) return fail("cannot create " + partial.string() + ": " + sqlite_error(dst.db, rc));
    sqlite3_backup* b = sqlite3_backup_init(dst.db, "main", src.db, "main");
    if (!b) return fail("cannot back up " + from.string() + ": " + sqlite3_errmsg(dst.db));
    for (int attempt = 0;; ++attempt) {
      rc = sqlite3_backup_step(b, -1);  // every page in one step (see backup.h)
      if (rc == SQLITE_DONE) break;
      if ((rc == SQLITE_BUSY || rc == SQLITE_LOCKED) && attempt < kRetries) {
        std::this_thread::sleep_for(kRetryWait);
        continue;
      }
      break;
    }
    out.pages = sqlite3_backup_pagecount(b);
    sqlite3_backup_finish(b);
    if (rc != SQLITE_DONE) return fail("backup of " + from.string() + " failed: " + sqlite3_errstr(rc));
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(dst.db, "PRAGMA page_size", -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
      out.page_size = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    st = nullptr;
    if (sqlite3_prepare_v2(dst.db, "PRAGMA integrity_check", -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW)
      out.integrity = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
    if (out.integrity != "ok")
      return fail("the copy of " + from.string() + " fails its integrity check: " +
                  (out.integrity.empty() ? std::string("not checked") : out.integrity));
    // Into the main file, so that the copy is one file (the source's WAL mode is kept).
    if (sqlite3_exec(dst.db, "PRAGMA wal_checkpoint(TRUNCATE)", nullptr, nullptr, nullptr) != SQLITE_OK)
      return fail("cannot checkpoint " + partial.string() + ": " + sqlite3_errmsg(dst.db));
  }
  fs::remove(partial.string() + "-wal", ec);
  fs::remove(partial.string() + "-shm", ec);
  if (!fsync_path(partial, O_RDONLY)) return fail("cannot fsync " + partial.string());
  // An older file's -wal and -shm beside the destination belong to that file: left there,
  // SQLite would apply the old WAL to the new copy when it is opened.
  fs::remove(to.string() + "-wal", ec);
  fs::remove(to.string() + "-shm", ec);
  fs::rename(partial, to, ec);
  if (ec) return fail("cannot rename " + partial.string() + " to " + to.string() + ": " + ec.message());
  const fs::path folder = to.has_parent_path() ? to.parent_path() : fs::path(".");
  fsync_path(folder, O_RDONLY | O_DIRECTORY);
  out.ok = true;
  out.message = std::to_string(out.pages) + " pages of " + std::to_string(out.page_size) + " bytes copied from " +
                from.string() + " to " + to.string() + "; integrity ok";
  return out;
}

}  // namespace physiod::db
