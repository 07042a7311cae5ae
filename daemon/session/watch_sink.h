// The session pipeline's results as WebSocket watch frames (DESIGN.md "WebSocket
// frames"): "imu" thinned to kImuFrameHz, "stride", "phase", "breath", "cue" (the protocol's
// events), "zone" (after each breath of a session), "session" (a start, the protocol's end:
// recovering, a stop), "model", "marker" and "status" (a device's); a start also says its
// phase (rest: the session's detector starts anew). The hub keeps for late
// joiners the latest of what says where things stand: each device's status, and of the
// session its state, phase, zone, last cue given, last breath and each output's model. The JSON
// is made here, on the pipeline's thread; the hub sends it outside its lock
// (api/watch_hub.h).
#pragma once

#include <cstdint>
#include <optional>

#include "api/calibration_views.h"
#include "api/watch_hub.h"
#include "daemon/session/pipeline_sink.h"
#include "model/common/exercise_phase.h"

namespace physiod::daemon::session {

class WatchSink final : public PipelineSink {
 public:
  explicit WatchSink(api::WatchHub& hub) : hub_(hub) {}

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
  // The guided calibration's state (daemon/calibration_run.h), kept for late joiners.
  void calibration(const api::ProcedureStatus& status);

  static constexpr double kImuFrameHz = 10.0;  // enough for a live trace on a phone

 private:
  api::WatchHub& hub_;
  double next_imu_frame_s_ = -1e300;  // session time of the next "imu" frame
  std::optional<std::int64_t> session_id_;  // the running session's
  ExercisePhase phase_ = ExercisePhase::rest;  // the last phase change's, for the start's frame
};

}  // namespace physiod::daemon::session
