// A session's raw IMU as a download (GET /api/v1/sessions/{id}/imu?format=csv|ndjson):
// read from the store one chunk (one second of samples, db/imu_chunk.h) at a time, each
// chunk a piece of the streamed body (api/backend.h StreamedExport), so that the daemon
// holds one second of samples whatever the session's length. Each sample is the driver's,
// rebuilt bit for bit from its counts (daemon/session/imu_chunker.h sample_from), at full
// precision (shortest round-trip numbers):
//   csv:    t_s,sequence,accel_{x,y,z}_mps2,gyro_{x,y,z}_rps,mag_{x,y,z}_uT,mag_fresh,mag_overflow,temp_c
//   ndjson: {"t_s", "sequence", "accel_mps2": [x, y, z], "gyro_rps", "mag_uT", "mag_fresh",
//            "mag_overflow", "temp_c"} per line
// t_s is the session time of the chip's sample (its data-ready edge). A running session's
// export is what is committed until the reader catches up with the store.
// Reads on the connection given, on the server's thread, one short transaction per chunk.
#pragma once

#include <cstdint>

#include "api/backend.h"
#include "db/database.h"

namespace physiod::daemon::records {

api::StreamedExport export_imu(const db::Database& db, std::int64_t session_id, api::ImuFormat format);

}  // namespace physiod::daemon::records
