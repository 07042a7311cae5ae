// Where the session stages' results go (session_stages.h): the watch (watch_sink.h) and
// the store (store_sink.h) live, a recorder in a replay. Called on the pipeline's thread,
// in session-time order; t_s is seconds on the session clock. An implementation must not
// block for long (it holds up the pipeline).
#pragma once

#include <cstdint>
#include <string>

#include "daemon/session/live_identification.h"
#include "daemon/session/session_input.h"
#include "model/phase/phase_detector.h"
#include "model/protocol/controller.h"

namespace physiod::daemon::session {

// The heart rate against the session's zone after a breath (the watch's "zone" frame).
struct ZoneReport {
  double t_s = 0.0;
  double hr_bpm = protocol::kNoValue;  // the controller's smoothed HR; NaN when none yet or lost
  double hr_max_bpm = 0.0, lower_bpm = 0.0, upper_bpm = 0.0, stop_bpm = 0.0;
  protocol::HrStatus hr_status = protocol::HrStatus::no_sample_yet;
  ExercisePhase phase = ExercisePhase::rest;  // as the controller has it
  protocol::Cue outstanding = protocol::Cue::none;
  bool stop_standing = false;
  int periods = 0;
};

// A running session brought back after an unclean stop (session_input.h SessionResume):
// its clock's 0 is now at t0_ns, and it goes on at t_s, gap_s after its last commit.
struct ResumedSession {
  std::int64_t session_id = 0;
  std::int64_t t0_ns = 0;
  double t_s = 0.0, gap_s = 0.0;
  std::int64_t last_seq = 0;  // the last committed sequence number
  bool recovering = false;    // the protocol had ended: the session records its recovery
  protocol::Cue standing_cue = protocol::Cue::stop;  // the last cue given (stop: the baseline's)
};

class PipelineSink {
 public:
  virtual ~PipelineSink() = default;
  // A sample as the driver read it (what the store keeps) and with the calibration in use
  // applied (what the stages and the watch see).
  virtual void imu_sample(double t_s, const drivers::imu::ImuSample& raw, const drivers::imu::ImuSample& calibrated) = 0;
  virtual void stride(const phase::StrideEvent& stride) = 0;
  virtual void phase_change(const phase::PhaseChange& change) = 0;
  // A breath and its live cleaning's verdicts (none outside a session).
  virtual void breath(double t_s, const signal::BreathRecord& breath, const BreathCleaning& cleaning) = 0;
  virtual void device_status(double t_s, const DeviceStatusInput& status) = 0;
  // The protocol controller's events (cues, cue followed or not, HR lost, periods, the
  // session's end) and its zone report after each breath of a session.
  virtual void protocol_event(const protocol::ProtocolEvent& event) = 0;
  virtual void zone(const ZoneReport& zone) = 0;
  // A live model's estimate (live_identification.h), every few grid points per output.
  virtual void model_snapshot(const LiveSnapshot& snapshot) = 0;
  // A session began, its clock's 0 at t0_ns (CLOCK_MONOTONIC), the phase detector at
  // imu_rate_hz; or it ended at t_s: ended_utc is the stop request's wall-clock time, empty
  // when the session stopped by itself (its recovery ended).
  virtual void session_started(std::int64_t session_id, std::int64_t t0_ns, double imu_rate_hz) = 0;
  virtual void session_stopped(std::int64_t session_id, double t_s, const std::string& ended_utc,
                               const SessionResults& results) = 0;
  // The stages stand again where the store stopped (nothing of the rebuild was published).
  virtual void session_resumed(const ResumedSession& resumed) = 0;
  // The coach's note at t_s of the running session (POST /api/v1/sessions/{id}/markers).
  virtual void marker(double t_s, const std::string& text) = 0;
};

}  // namespace physiod::daemon::session
