// The database's start-up check (see integrity_check.h).
#include "daemon/integrity_check.h"

namespace physiod::daemon {

IntegrityCheck::IntegrityCheck(std::filesystem::path path, Logger& log)
    : thread_([this, path = std::move(path), &log] {
        std::string r;
        try {
          const db::Database own = db::Database::open(path, db::OpenOptions{db::CheckKind::none});
          r = db::check_integrity(own, db::CheckKind::quick);
        } catch (const std::exception& e) {
          r = e.what();
        }
        if (r == "ok") log.info("physiod: database " + path.string() + " quick_check ok");
        else log.error("physiod: database " + path.string() + " quick_check failed: " + r);
        std::lock_guard lock(mutex_);
        result_ = std::move(r);
      }) {}

IntegrityCheck::~IntegrityCheck() {
  if (thread_.joinable()) thread_.join();
}

std::string IntegrityCheck::result() const {
  std::lock_guard lock(mutex_);
  return result_;
}

}  // namespace physiod::daemon
