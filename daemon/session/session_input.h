// What the device services hand the session pipeline (session_pipeline.h): typed events,
// each stamped on CLOCK_MONOTONIC by its service. Device threads drive devices and
// nothing else; every stage (phase, protocol, identification, storage) is the pipeline's.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "daemon/session/calibration_in_use.h"
#include "drivers/device_state.h"
#include "drivers/imu/imu_sample.h"
#include "model/protocol/controller.h"
#include "model/signal/breath_record.h"

namespace physiod::daemon::session {

// The samples one step of the IMU thread read, in the chip's order (t_ns increasing).
struct ImuBatch {
  std::vector<drivers::imu::ImuSample> samples;
  double rate_hz = 0.0;  // the chip's output data rate they were taken at
};

// One breath as the gas driver delivered it; its receive time is breath.received_ns.
struct BreathInput {
  signal::BreathRecord breath;
};

// A device's state changed (or its message did).
struct DeviceStatusInput {
  std::string device;  // "imu", "gas"
  drivers::DeviceState state = drivers::DeviceState::not_started;
  std::string detail;
  std::int64_t t_ns = 0;  // when the service saw it
};

class SessionStages;

// What a resume brings back (session_manager.h): the stored session's committed inputs
// run through the stages again, muted, so that they stand where the store stops, and the
// session time the session goes on at.
struct SessionResume {
  double t_s = 0.0;            // the session time at the resume: the newest committed row's,
                               // plus the time without a daemon (on the session clock)
  double gap_s = 0.0;          // of that, the time since the last commit
  std::int64_t last_seq = 0;   // the last committed sequence number: the store goes on after it
  // Runs the committed inputs through the stages (stored_inputs.h); "" or why it could not.
  std::function<std::string(SessionStages&)> rebuild;
};

// A session starts, stops or resumes, or the coach marks a moment of it (session_manager.h);
// or the calibration applied between sessions changes (a calibration made active, and at
// the daemon's start), so that the watch's IMU frames are calibrated outside sessions too.
// It travels the same queue and merge as the data, so every stage sees it at one defined
// point of the stream, and a marker after its session's stop is not the session's.
struct SessionControl {
  enum class Kind { start, stop, resume, marker, calibration };
  Kind kind = Kind::start;
  std::int64_t session_id = 0;
  std::int64_t t_ns = 0;   // when it was asked (CLOCK_MONOTONIC); a start is the new session clock's 0
  std::string ended_utc;   // stop: the session's UTC end, as stored
  // start, resume: the session's UTC at t_s = 0 (started_utc); a stop that brings no
  // ended_utc (the recovery's end) ends at this plus its t_s, on the session clock.
  std::chrono::system_clock::time_point started_utc{};
  protocol::ProtocolOptions protocol;  // start: the athlete's HRmax (or age) and the protocol
  std::optional<double> mass_kg;       // start: the athlete's, when known (models per kg)
  std::string software;                // start: the version that runs it (in every model)
  CalibrationInUse calibration;        // start: the IMU calibration, fixed for the session;
                                       // calibration: the one between sessions
  std::vector<std::string> calibration_warnings;  // start: a sensor left uncalibrated, and why
  std::optional<SessionResume> resume;  // resume
  std::string marker_text;              // marker: the coach's note
  double marker_t_s = 0.0;              // marker: the moment it marks (session time, s)
};

using SessionInput = std::variant<ImuBatch, BreathInput, DeviceStatusInput, SessionControl>;

}  // namespace physiod::daemon::session
