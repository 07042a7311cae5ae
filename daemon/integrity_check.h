// The database's start-up check, run once the HTTP socket is open: PRAGMA quick_check
// (db/database.h CheckKind::quick, O(N) in the file's pages) on a thread of its own, so
// that a large database does not delay serving. Health reports "checking" until it ends,
// then "ok" or SQLite's first complaint (logged as an error).
#pragma once

#include <mutex>
#include <string>
#include <thread>

#include "daemon/log.h"
#include "db/database.h"

namespace physiod::daemon {

class IntegrityCheck {
 public:
  // Starts the check on `database` (which must outlive this object).
  IntegrityCheck(const db::Database& database, Logger& log);
  ~IntegrityCheck();
  IntegrityCheck(const IntegrityCheck&) = delete;
  IntegrityCheck& operator=(const IntegrityCheck&) = delete;

  static constexpr const char* kChecking = "checking";
  std::string result() const;

 private:
  mutable std::mutex mutex_;  // guards result_
  std::string result_ = kChecking;
  std::jthread thread_;  // last: starts after everything above exists
};

}  // namespace physiod::daemon
