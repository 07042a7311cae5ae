// Sessions as the API sees them (POST /api/v1/sessions, .../{id}/stop, GET .../{id}): a
// start checks that none is running and records the athlete and the session in the
// store, then tells the pipeline (session_input.h SessionControl), which restarts the
// session clock and stores what follows under the session's id; a stop tells the
// pipeline, which stores the stop behind the session's last rows. One session at a time
// (the store refuses a second, naming the running one).
// At start-up, a session left running by an unclean stop (a crash, kill -9) is resumed
// when its last commit was made in this boot at most `resume_within` ago (on
// CLOCK_MONOTONIC, db/boot_clock.h): the same id, its stages brought back from its
// committed inputs (session_input.h SessionResume), its clock going on across the time
// without a daemon (a gap in its rows, an event). Otherwise (later, another boot, whose
// clocks say nothing of the time between) it is marked interrupted.
// Called from the server's thread only; reads and writes the daemon's own connection.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "api/backend.h"
#include "daemon/session/input_queue.h"
#include "db/database.h"
#include "db/rows.h"
#include "drivers/monotonic_clock.h"

namespace physiod::daemon::session {

class SessionManager {
 public:
  // `clock` times the start and stop it hands the pipeline (the pipeline's own clock).
  // The restart window of the issue (60 s): a daemon that systemd restarts after a crash is
  // back within seconds; a session left longer has lost too much of its protocol.
  static constexpr std::chrono::seconds kResumeWithin{60};

  SessionManager(db::Database& database, InputQueue& pipeline, std::string software_version,
                 drivers::MonotonicClock clock = {}, std::chrono::seconds resume_within = kResumeWithin);

  api::SessionReply start(const api::SessionStart& request);
  api::SessionReply stop(std::int64_t id);
  api::SessionReply view(std::int64_t id) const;
  // Deletes a finished session with every row of it (erased from the file:
  // db/session_store.h); the live one, or one whose stop is not stored yet, is refused (409).
  api::SessionReply remove(std::int64_t id);
  // The coach's marker: for the running session through the pipeline (at t_s, default now,
  // never later than now), after every row before it; for a finished one stored at once
  // (its t_s required, within the session); 409 while a stop is being stored.
  api::MarkerReply mark(std::int64_t id, const api::MarkerRequest& request);
  // The stored sessions a list asks for, newest first, with the next page's cursor.
  api::SessionPage list(const api::SessionQuery& query) const;

  // The session running now (told to the pipeline, or live in the store), if any.
  std::optional<std::int64_t> running();
  // Tells the pipeline the calibration to apply between sessions: the active one of each
  // sensor (at the start-up, and after a calibration is made active).
  void apply_active_calibration();

  // How many sessions the start-up found left running and marked interrupted.
  int interrupted_at_start() const { return interrupted_at_start_; }
  // The session the start-up resumed, and how long after its last commit (wall time).
  std::optional<std::int64_t> resumed_at_start() const { return resumed_at_start_; }
  double resumed_after_s() const { return resumed_after_s_; }

 private:
  std::optional<api::SessionView> load(std::int64_t id) const;
  // The summary of GET /api/v1/sessions/{id} from the stored rows; `protocol` its protocol_json.
  api::SessionSummary summary(std::int64_t id, double last_t_s, const nlohmann::json& protocol) const;
  // A session stops by itself at the end of its recovery (session_stages.h): once the
  // store has it stopped, it is no longer the live one.
  void forget_finished();
  // The live session the start-up found, resumed when it can be; false: not resumable.
  bool resume(const db::StoredSession& s, std::chrono::seconds within);

  db::Database& database_;
  InputQueue& pipeline_;
  const std::string software_version_;
  const drivers::MonotonicClock clock_;
  int interrupted_at_start_ = 0;
  std::optional<std::int64_t> resumed_at_start_;
  double resumed_after_s_ = 0.0;
  // The session the pipeline was told to run: the store's state lags it by up to one
  // commit interval, so a stop answered from the store alone could be repeated. A session
  // that stopped by itself is forgotten once the store says so (forget_finished).
  std::optional<std::int64_t> live_;
  // live_'s UTC at t_s = 0 and its t_s = 0 on clock_: a stop's UTC is the start's plus
  // the session's duration on the monotonic clock (one clock for the whole session,
  // whatever the wall clock does meanwhile, e.g. its first synchronisation).
  std::chrono::system_clock::time_point live_started_utc_{};
  std::int64_t live_zero_ns_ = 0;
};

}  // namespace physiod::daemon::session
