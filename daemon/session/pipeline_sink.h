// Where the session pipeline's results go: the watch (watch_sink.h) today, the store
// next. Called on the pipeline's thread, in session-time order; t_s is seconds on the
// session clock. An implementation must not block for long (it holds up the pipeline).
#pragma once

#include <cstdint>
#include <string>

#include "daemon/session/session_input.h"
#include "model/phase/phase_detector.h"

namespace physiod::daemon::session {

class PipelineSink {
 public:
  virtual ~PipelineSink() = default;
  virtual void imu_sample(double t_s, const drivers::imu::ImuSample& sample) = 0;
  virtual void stride(const phase::StrideEvent& stride) = 0;
  virtual void phase_change(const phase::PhaseChange& change) = 0;
  virtual void breath(double t_s, const signal::BreathRecord& breath) = 0;
  virtual void device_status(double t_s, const DeviceStatusInput& status) = 0;
  // A session began, its clock's 0 at t0_ns (CLOCK_MONOTONIC), or ended at t_s.
  virtual void session_started(std::int64_t session_id, std::int64_t t0_ns) = 0;
  virtual void session_stopped(std::int64_t session_id, double t_s, const std::string& ended_utc) = 0;
};

}  // namespace physiod::daemon::session
