// Sessions as the API sees them (POST /api/v1/sessions, .../{id}/stop, GET .../{id}): a
// start checks that none is running and records the athlete and the session in the
// store, then tells the pipeline (session_input.h SessionControl), which restarts the
// session clock and stores what follows under the session's id; a stop tells the
// pipeline, which stores the stop behind the session's last rows. One session at a time
// (the store refuses a second, naming the running one). At start-up a session left
// running by an unclean stop is marked interrupted (resuming it is not built yet).
// Called from the server's thread only; reads and writes the daemon's own connection.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "api/backend.h"
#include "daemon/session/input_queue.h"
#include "db/database.h"
#include "drivers/monotonic_clock.h"

namespace physiod::daemon::session {

class SessionManager {
 public:
  // `clock` times the start and stop it hands the pipeline (the pipeline's own clock).
  SessionManager(db::Database& database, InputQueue& pipeline, std::string software_version,
                 drivers::MonotonicClock clock = {});

  api::SessionReply start(const api::SessionStart& request);
  api::SessionReply stop(std::int64_t id);
  api::SessionReply view(std::int64_t id) const;

  // How many sessions the start-up found left running and marked interrupted.
  int interrupted_at_start() const { return interrupted_at_start_; }

 private:
  std::optional<api::SessionView> load(std::int64_t id) const;

  db::Database& database_;
  InputQueue& pipeline_;
  const std::string software_version_;
  const drivers::MonotonicClock clock_;
  int interrupted_at_start_ = 0;
  // The session the pipeline was told to run: the store's state lags it by up to one
  // commit interval, so a stop answered from the store alone could be repeated.
  std::optional<std::int64_t> live_;
};

}  // namespace physiod::daemon::session
