// The session's stages, in the order DESIGN.md draws them, as one object with no thread,
// no queue and no clock of its own: it is handed merged inputs in time order
// (time_merge.h) and publishes every result to its sink. The pipeline's thread drives it
// live (session_pipeline.h); `physio replay` drives the same object with a stored
// session's inputs, so that a replay runs exactly the code that ran live.
//
// Stages today, per session:
//   the IMU calibration in use (calibration_in_use.h), fixed for the session; between
//     sessions the active one, which SessionControl::Kind::calibration sets;
//   phase detector (model/phase/phase_detector.h), none at an IMU rate it refuses;
//   protocol controller (model/protocol/controller.h): the cues, from the heart rate of
//     each breath and the detector's phase changes, with a tick per session second so
//     that its timers (cue not followed, HR lost, session end) fire between breaths; a
//     "zone" report after each breath (the smoothed HR against the thresholds);
//   live identification (live_identification.h): the breaths' cleaning, the 1-s grid
//     and the two live FIR models of VO2 and VCO2 on the phase, with their snapshots;
//   the session's end: after the controller's session_ended, the recovery
//     (ProtocolOptions::recovery_s) is recorded and the session stops by itself, unless
//     a stop came first.
// The session clock (t_s) is seconds since t0_ns on CLOCK_MONOTONIC; it restarts at a
// session start (before any, the daemon's start). A resume (session_input.h SessionResume)
// runs the running session's committed inputs through these same stages, muted, then sets
// the clock so that the session goes on at the resume's t_s.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "daemon/log.h"
#include "daemon/session/live_identification.h"
#include "daemon/session/pipeline_sink.h"
#include "daemon/session/time_merge.h"
#include "model/phase/phase_detector.h"
#include "model/protocol/controller.h"

namespace physiod::daemon::session {

struct StagesStatus {
  std::optional<ExercisePhase> phase;  // none before the first IMU sample
  double phase_confidence = 0.0;
  std::uint64_t imu_samples = 0, breaths = 0;
  std::optional<std::int64_t> session_id;
};

class SessionStages {
 public:
  // live: the live identification's options of every session (the start sets the mass
  // and the software); the defaults are the live ones (live_identification.h).
  SessionStages(double imu_rate_hz, std::int64_t t0_ns, PipelineSink& sink, Logger& log,
                LiveIdentificationOptions live = {});

  // The IMU's output data rate changed (a new detector at that rate).
  void set_imu_rate(double rate_hz);
  double imu_rate_hz() const { return rate_hz_; }
  void process(const MergedInput& m);
  StagesStatus status() const;

  // The controller's clock-only input, every session second.
  static constexpr double kTickPeriod_s = 1.0;

 private:
  void feed_imu(double t_s, const drivers::imu::ImuSample& s);
  void feed_breath(double t_s, const signal::BreathRecord& b);
  void control(const SessionControl& c, std::int64_t t_ns);
  void resume(const SessionControl& c, std::int64_t t_ns);
  // The session's end: its results to the sink; ended_utc empty when it stopped by itself.
  void finish(double t_s, const std::string& ended_utc);
  void tick(double t_s);
  void publish(const protocol::FeedResult& r);
  double session_time_s(std::int64_t t_ns) const { return static_cast<double>(t_ns - t0_ns_) * 1e-9; }

  PipelineSink& sink_;
  PipelineSink* out_;  // sink_, or nowhere while a resume rebuilds (session_stages.cpp)
  Logger& live_log_;
  Logger* log_;        // live_log_, or the rebuild's own (its errors only)
  const LiveIdentificationOptions live_options_;
  std::int64_t t0_ns_;
  std::optional<std::int64_t> session_id_;
  std::chrono::system_clock::time_point started_utc_{};  // the session's UTC at t_s = 0
  double rate_hz_;
  std::optional<phase::PhaseDetector> detector_;        // none at a rate it refuses
  std::optional<protocol::ProtocolController> protocol_;  // while a session runs
  std::optional<LiveIdentification> live_;                // while a session runs
  std::vector<LiveSnapshot> snapshots_;                   // scratch
  double next_tick_s_ = 0.0;
  protocol::Cue last_cue_ = protocol::Cue::stop;  // the session's last cue (a resume tells it again)
  bool protocol_ended_ = false;                   // the session records its recovery
  CalibrationInUse calibration_;                  // the session's, or between_sessions_ outside one
  CalibrationInUse between_sessions_;             // the active one (identity until told)
  std::optional<double> stop_due_s_;              // the recovery's end: the session stops then
  bool rebuilding_ = false;                       // a resume runs the stored inputs
  std::uint64_t imu_samples_ = 0, breaths_ = 0;
  std::optional<double> previous_imu_s_;  // the last sample's time and sequence, for gap events
  std::uint64_t previous_sequence_ = 0;
};

}  // namespace physiod::daemon::session
