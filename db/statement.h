// RAII wrapper of one prepared SQLite statement: bind, step, read columns.
// Every failure throws DbError carrying SQLite's message and the SQL.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace physiod::db {

class DbError : public std::runtime_error {
 public:
  DbError(const std::string& what, int sqlite_code = SQLITE_ERROR)
      : std::runtime_error(what), code_(sqlite_code) {}
  int sqlite_code() const { return code_; }

 private:
  int code_;
};

// Whether an error is the storage's state rather than the request's or the code's: the file
// locked by another connection (SQLITE_BUSY, SQLITE_LOCKED), an I/O error, the disk full,
// the file unopenable, read-only or not a database (https://sqlite.org/rescode.html).
// A constraint, a mismatch or a misuse is not.
bool is_unavailable(const DbError& e);

class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, double v);
  Statement& bind(int index, std::int64_t v);
  Statement& bind(int index, std::string_view v);
  Statement& bind_null(int index);
  Statement& bind_blob(int index, std::span<const std::uint8_t> v);
  Statement& bind(int index, std::optional<double> v) { return v ? bind(index, *v) : bind_null(index); }

  // Advances; true while a row is available, false when done.
  bool step();
  // Runs a statement that returns no rows.
  void run() { while (step()) {} }
  void reset();

  std::int64_t column_int(int i) const;
  double column_double(int i) const;
  std::optional<double> column_optional_double(int i) const;
  std::string column_text(int i) const;
  std::span<const std::uint8_t> column_blob(int i) const;  // valid until the next step/reset
  bool column_is_null(int i) const;

 private:
  [[noreturn]] void fail(int rc, std::string_view what) const;
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
};

}  // namespace physiod::db
