// A breath as the session store keeps it (db/rows.h StoredBreath) and back, as
// imu_chunker.h does for the IMU: the record's values and flags, its receive time on the
// session clock beside the analyser's own, and the verdict. The store sink writes with
// it, a replay reads with it, so the two cannot drift apart.
#pragma once

#include <cstdint>

#include "db/rows.h"
#include "model/signal/breath_record.h"

namespace physiod::daemon::session {

db::StoredBreath stored_breath(const signal::BreathRecord& b, std::int64_t session_id, std::int64_t seq, double t_s,
                               db::BreathVerdict verdict);

// The record a stored breath was made from; received_ns as the caller's clock has it
// (the stored t_s is on the session clock).
signal::BreathRecord breath_record(const db::StoredBreath& b, std::int64_t received_ns);

}  // namespace physiod::daemon::session
