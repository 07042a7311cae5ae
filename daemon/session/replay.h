// A stored session run again through the session's stages (session_stages.h), from its
// raw inputs alone: the IMU chunks (the chip's counts, db/imu_chunk.h, back into the
// driver's samples bit for bit by imu_chunker.h) and the breaths at their receive times,
// between the session's start and stop. The stored phases, strides, cues, live model
// snapshots and whole-session models are ignored and recomputed, then compared with the stored ones row by row
// (class, t_s, payload text) in the order they were made: equal when the stages computed
// the same numbers, since the payloads print doubles in their shortest round-trip form.
//
// Exact when the live merge released every item in its own time order. It cannot be
// exact for an item the live merge restamped (an input later than its watermark,
// counted in health as late_inputs) nor across an IMU rate change within the session
// (the replay runs the detector at the session's starting rate); the comparison then
// names the first row that differs.
//
// Memory: one IMU chunk (one second) at a time, the breaths and events of the session.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "daemon/log.h"
#include "daemon/session/event_rows.h"
#include "db/database.h"

namespace physiod::daemon::session {

enum class ReplayStatus {
  identical,  // the recomputed rows equal the stored ones
  prefix,     // a session that did not stop (interrupted, or still running): the stored
              // rows equal the replay's first rows (the rest was not committed)
  different,  // a row differs (first_difference says which)
  failed,     // no such session, or what it stores cannot be replayed (message)
};
std::string_view to_string(ReplayStatus s);

struct ReplayResult {
  ReplayStatus status = ReplayStatus::failed;
  std::string message;
  std::uint64_t imu_samples = 0, breaths = 0;
  std::vector<EventRow> replayed;  // the recomputed stride, phase, cue and model rows, in order
  std::vector<EventRow> stored;    // the stored rows of those kinds, in seq order
  std::optional<std::size_t> first_difference;  // index into both, when they differ
  std::string grid_csv;  // the session's identification grid (live_identification.h), when it stopped
};

ReplayResult replay_session(const db::Database& db, std::int64_t session_id, Logger& log);

}  // namespace physiod::daemon::session
