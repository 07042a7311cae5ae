// The database's start-up check, run once the HTTP socket is open: PRAGMA quick_check
// (db/database.h CheckKind::quick, O(N) in the file's pages) on a thread and a
// connection of its own, so that a large database delays neither serving nor the API's
// reads on the daemon's connection (WAL: the check reads a snapshot while the writer goes
// on). Health reports "checking" until it ends, then "ok" or SQLite's first complaint
// (logged as an error).
#pragma once

#include <filesystem>
#include <mutex>
#include <string>
#include <thread>

#include "daemon/log.h"
#include "db/database.h"

namespace physiod::daemon {

class IntegrityCheck {
 public:
  // Starts the check of the database file at `path` (already opened and migrated by the
  // daemon).
  IntegrityCheck(std::filesystem::path path, Logger& log);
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
