// The session pipeline's results into the session store (db/store_writer.h): while a
// session runs, every breath (raw values, flags, and its receive time on the session
// clock beside the analyser's) and every event (phase, stride, the protocol's cues and
// events, device status, the session's start and stop) and every live model snapshot is queued for the writer with the session's next sequence
// number; the stop queues the state change behind the session's last rows. Outside a
// session nothing is stored. The raw IMU goes in one-second chunks of the chip's counts
// (imu_chunker.h), offered to the writer's bounded IMU lane (dropped first and counted
// when the disk is slower than the data).
// Called on the pipeline's thread only.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "daemon/session/event_rows.h"
#include "daemon/session/imu_chunker.h"
#include "daemon/session/pipeline_sink.h"
#include "db/store_writer.h"

namespace physiod::daemon::session {

class StoreSink final : public PipelineSink {
 public:
  explicit StoreSink(db::StoreWriter& writer) : writer_(writer) {}

  void imu_sample(double t_s, const drivers::imu::ImuSample& raw, const drivers::imu::ImuSample& calibrated) override;
  void stride(const phase::StrideEvent& stride) override;
  void phase_change(const phase::PhaseChange& change) override;
  void breath(double t_s, const signal::BreathRecord& breath, const BreathCleaning& cleaning) override;
  void device_status(double t_s, const DeviceStatusInput& status) override;
  void protocol_event(const protocol::ProtocolEvent& event) override;
  void zone(const ZoneReport& zone) override;
  void model_snapshot(const LiveSnapshot& snapshot) override;
  void session_started(std::int64_t session_id, std::int64_t t0_ns, double imu_rate_hz) override;
  void session_stopped(std::int64_t session_id, double t_s, const std::string& ended_utc,
                       const SessionResults& results) override;
  void session_resumed(const ResumedSession& resumed) override;
  void marker(double t_s, const std::string& text) override;

 private:
  void event(EventRow row);
  void store_chunk(const db::ImuChunk& chunk);

  db::StoreWriter& writer_;
  std::optional<std::int64_t> session_id_;
  std::optional<ImuChunker> chunker_;  // while a session runs
  std::int64_t seq_ = 0;  // the last sequence number given in this session
};

}  // namespace physiod::daemon::session
