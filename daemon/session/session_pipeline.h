// The session pipeline (DESIGN.md): one thread that takes the device services' typed
// inputs through a bounded queue (input_queue.h), merges them in time order behind a
// watermark (time_merge.h) and hands them to the session's stages (session_stages.h:
// phase detector, protocol controller), which publish to a sink (pipeline_sink.h). The
// stages live here and not on the device threads, so that a bus drop and the stream's
// reopening do not reset the phase. It knows neither Beast nor SQLite. An exception in a
// stage is caught at the thread's boundary (device_thread.h), logged, counted, and the
// loop goes on.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "api/fault_counters.h"
#include "daemon/calibration_run.h"
#include "daemon/log.h"
#include "daemon/session/input_queue.h"
#include "daemon/session/pipeline_sink.h"
#include "daemon/session/session_stages.h"
#include "daemon/session/time_merge.h"
#include "drivers/monotonic_clock.h"

namespace physiod::daemon::session {

struct SessionPipelineOptions {
  drivers::MonotonicClock clock;  // what the devices stamp their inputs with (the same clock)
  std::int64_t t0_ns = 0;         // `clock` at session time 0 (outside a session: the daemon's start)
  // The merge's watermark. An IMU sample waits for its thread's next step (20 ms) and a
  // breath for the gas thread's next poll (20 ms) before either is queued; 250 ms covers
  // a dozen such steps of scheduling delay on a loaded 4-core gateway and is far below
  // the protocol's time scales (its cues are debounced over seconds, METHOD.md). Wall time:
  // on an accelerated clock the merge waits speed times as long in clock time.
  std::chrono::milliseconds watermark{250};
  // IMU batches waiting at most: the IMU thread queues one per 20-ms step, so 250 is 5 s
  // of samples (about 1.2 MB at 1125 Hz) before the newest are dropped.
  std::size_t imu_queue_batches = 250;
  // The phase detector's sample rate until the IMU reports its own.
  double imu_rate_hz = 1125.0;
  // The guided calibration, fed every raw IMU sample in time order before the stages
  // (which see them calibrated) and asked to publish at every step; none: no calibration.
  CalibrationRun* calibration = nullptr;
};

// The live state, for the health endpoint.
struct PipelineStatus {
  std::optional<ExercisePhase> phase;  // none before the first IMU sample
  double phase_confidence = 0.0;
  std::uint64_t imu_samples = 0, breaths = 0, dropped_imu_batches = 0, late_items = 0;
};

class SessionPipeline {
 public:
  SessionPipeline(SessionPipelineOptions options, PipelineSink& sink, Logger& log, api::FaultCounters& faults);
  ~SessionPipeline();
  SessionPipeline(const SessionPipeline&) = delete;
  SessionPipeline& operator=(const SessionPipeline&) = delete;

  // Where the device services push (thread-safe).
  InputQueue& input() { return queue_; }
  PipelineStatus status() const;

  static constexpr std::chrono::milliseconds kPollWait{20};

 private:
  void run(std::stop_token stop);
  void take(std::chrono::milliseconds wait, std::stop_token stop);
  void step(std::stop_token stop);
  // At the stop, after the loop: everything queued and everything behind the watermark.
  void drain(std::stop_token stop);

  const SessionPipelineOptions options_;
  Logger& log_;
  api::FaultCounters& faults_;
  InputQueue queue_;
  // The thread's own.
  TimeMerge merge_;
  SessionStages stages_;
  std::vector<SessionInput> inputs_;
  mutable std::mutex mutex_;  // guards status_
  PipelineStatus status_;
  std::jthread thread_;  // last: starts after everything above exists
};

}  // namespace physiod::daemon::session
