// SQL on a database file from outside (see sqlite_rows.h).
#include "tests/support/sqlite_rows.h"

#include <sqlite3.h>

namespace physiod::test {
namespace {

constexpr int kBusyTimeoutMs = 5000;  // longer than any commit of the daemon's writer

}  // namespace

bool execute(const std::filesystem::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  const bool ok = sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK &&
                  sqlite3_busy_timeout(h, kBusyTimeoutMs) == SQLITE_OK &&
                  sqlite3_exec(h, sql.c_str(), nullptr, nullptr, nullptr) == SQLITE_OK;
  sqlite3_close(h);
  return ok;
}

std::vector<std::vector<std::string>> query_rows(const std::filesystem::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  std::vector<std::vector<std::string>> rows;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK &&
      sqlite3_busy_timeout(h, kBusyTimeoutMs) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr) == SQLITE_OK) {
      while (sqlite3_step(st) == SQLITE_ROW) {
        std::vector<std::string>& row = rows.emplace_back();
        for (int i = 0; i < sqlite3_column_count(st); ++i) {
          const unsigned char* t = sqlite3_column_text(st, i);
          row.emplace_back(t ? reinterpret_cast<const char*>(t) : "");
        }
      }
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(h);
  return rows;
}

std::vector<std::string> query(const std::filesystem::path& db, const std::string& sql) {
  std::vector<std::vector<std::string>> rows = query_rows(db, sql);
  return rows.empty() ? std::vector<std::string>{} : std::move(rows.front());
}

long long session_rows_up_to(const std::filesystem::path& db, long long session, long long h) {
  const std::string where = " WHERE session_id = " + std::to_string(session) + " AND seq <= " + std::to_string(h);
  long long n = 0;
  for (const char* table : {"breaths", "events", "imu_chunks", "model_snapshots", "models"}) {
    const std::vector<std::string> row = query(db, std::string("SELECT COUNT(*) FROM ") + table + where);
    if (row.empty()) return -1;
    n += std::stoll(row[0]);
  }
  return n;
}

}  // namespace physiod::test
