// A stored session's inputs, back in the order the live merge released them: its start
// (the athlete's HRmax or age, mass and the software, as session_manager.cpp gives them),
// its breaths at their receive times, its raw IMU chunks (the chip's counts back into the
// driver's samples bit for bit, imu_chunker.h) and its stop when it has one, on the
// session clock (t_ns = t_s * 1e9, the start at 0). `physio replay` runs a stopped session
// through fresh stages with them (replay.h); a resume after an unclean stop runs the
// running session's committed inputs through the pipeline's stages to bring them back to
// where the store stops (session_stages.h).
// Reads in short transactions (db/session_reader.h); one IMU chunk in memory at a time.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "daemon/session/session_input.h"
#include "daemon/session/time_merge.h"
#include "db/database.h"

namespace physiod::daemon::session {

struct StoredStart {
  SessionControl start;                // Kind::start at t_ns 0
  std::optional<double> imu_rate_hz;   // the detector's rate at the start (its session event,
                                       // none before it is committed): needed to run it again
  std::optional<double> stop_t_s;      // the stop's session time, when it stopped
};

struct StoredStartRead {
  std::optional<StoredStart> start;  // none when the session holds no protocol (message)
  std::string message;
};

// The start as the session's row, its athlete and its stored events say it; running its
// inputs again needs the start's rate too (`requires_rate`: message when it is missing).
StoredStartRead read_stored_start(const db::Database& db, std::int64_t session_id, bool requires_rate = true);

// Calls run for every input in time order: the start, then breaths and IMU samples, then
// the stop when `start` has one. `start` has its rate. Returns "" or what could not be read (a stored t_s that
// is not a whole ns of the session clock); nothing is run then.
std::string feed_stored_inputs(const db::Database& db, std::int64_t session_id, const StoredStart& start,
                               const std::function<void(const MergedInput&)>& run);

}  // namespace physiod::daemon::session
