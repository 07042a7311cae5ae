// Re-fits of a stored session's models on request (GET /api/v1/sessions/{id}/models/
// {output}?kernel=tc|ss|dc|di|auto&order=N, issue 15): the output fitted again on the
// session's stored identification grid (session_grids, the session.csv its whole-session
// models were fitted on) with the whole-session model's stored options, the kernel and
// the order as asked; the fitted-model JSON of DESIGN.md, as `physio fit` on the
// session.csv with those options writes it.
//
// One re-fit at a time (a second is answered too_many_requests, 429), bounded to kBound:
// the fit runs on a thread of its own with a connection of its own (a read of two rows and
// then pure computation), and the caller waits at most kBound for it; a fit that takes
// longer is answered Unavailable (503), goes on to its end unseen and keeps the next ones
// out until then (it cannot be cut: identification::fit_fir has no cancellation).
// refit() is thread-safe: the server runs it on its re-fit threads (api/server_options.h).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "api/backend.h"
#include "db/database.h"

namespace physiod::daemon::records {

// The re-fit on a connection (no thread, no clock).
api::ExportReply refit_stored_model(const db::Database& db, std::int64_t session_id, const api::RefitRequest& request,
                                    const std::string& software);

class ModelRefits {
 public:
  // The bound: a 12-min session's re-fit takes well under a second on the gateway
  // (an order-400 fit of 720 samples; auto tries four kernels); 10 s means a request that
  // would hold a thread for too long, not a slow gateway.
  static constexpr std::chrono::milliseconds kBound{10000};

  ModelRefits(std::filesystem::path database, std::string software, std::chrono::milliseconds bound = kBound);
  api::ExportReply refit(std::int64_t session_id, const api::RefitRequest& request) const;
  // A re-fit is computing (also one whose caller stopped waiting).
  bool running() const { return *busy_; }

 private:
  const std::filesystem::path database_;
  const std::string software_;
  const std::chrono::milliseconds bound_;
  // Shared with the fit's thread, which may outlive a caller that stopped waiting.
  std::shared_ptr<std::atomic<bool>> busy_ = std::make_shared<std::atomic<bool>>(false);
};

}  // namespace physiod::daemon::records
