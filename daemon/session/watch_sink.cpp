// Watch frames of the pipeline's results (see watch_sink.h).
#include "daemon/session/watch_sink.h"

#include "api/breath_json.h"
#include "api/calibration_procedure_json.h"
#include "api/json_text.h"
#include "drivers/monotonic_clock.h"
#include "daemon/imu_json.h"
#include "daemon/session/event_rows.h"
#include "daemon/session/live_model_json.h"
#include "daemon/session/protocol_json.h"
#include "daemon/session/session_json.h"

namespace physiod::daemon::session {

using api::KeptFor;
using api::WatchClass;

namespace {

// A frame's text with "made_ns": CLOCK_MONOTONIC (the real one, whatever the session
// clock's speed) when the pipeline made it, so that a client on the gateway measures the
// delivery latency against its own clock (bench/watch_load).
std::string frame_text(nlohmann::ordered_json frame) {
  frame["made_ns"] = drivers::monotonic_now_ns();
  return api::json_text(frame);
}

}  // namespace

void WatchSink::imu_sample(double t_s, const drivers::imu::ImuSample&, const drivers::imu::ImuSample& sample) {
  if (t_s < next_imu_frame_s_) return;
  hub_.publish(WatchClass::imu, frame_text(imu_sample_json(t_s, sample)));
  next_imu_frame_s_ = t_s + 1.0 / kImuFrameHz;
}

void WatchSink::stride(const phase::StrideEvent& stride) {
  hub_.publish(WatchClass::stride, frame_text(stride_json(stride)));
}

void WatchSink::phase_change(const phase::PhaseChange& c) {
  phase_ = c.to;
  hub_.publish_kept(KeptFor::session, "phase", WatchClass::phase,
                    frame_text(phase_change_json(c.t_s, c.t_start_s, c.from, c.to, c.confidence)));
}

void WatchSink::breath(double t_s, const signal::BreathRecord& breath, const BreathCleaning& cleaning) {
  auto frame = api::breath_frame_json(breath, t_s);
  frame["cleaning"] = cleaning_json(cleaning);
  hub_.publish_kept(KeptFor::session, "breath", WatchClass::breath, frame_text(frame));
}

void WatchSink::model_snapshot(const LiveSnapshot& s) {
  hub_.publish_kept(KeptFor::session, "model " + s.column, WatchClass::model, frame_text(live_model_json(s)));
}

void WatchSink::protocol_event(const protocol::ProtocolEvent& e) {
  // The last cue given is where the coach stands; the protocol's other events (a cue
  // followed, hr lost, ...) are news of the moment.
  if (e.cue != protocol::Cue::none)
    hub_.publish_kept(KeptFor::session, "cue", WatchClass::cue, frame_text(protocol_event_json(e)));
  else
    hub_.publish(WatchClass::cue, frame_text(protocol_event_json(e)));
  if (e.kind == protocol::EventKind::session_ended && session_id_)
    hub_.publish_kept(KeptFor::session, "session", WatchClass::session,
                      frame_text(session_json(*session_id_, "recovering", e.t_s)));
}

void WatchSink::zone(const ZoneReport& z) {
  hub_.publish_kept(KeptFor::session, "zone", WatchClass::zone, frame_text(zone_json(z)));
}

void WatchSink::session_started(std::int64_t session_id, std::int64_t, double) {
  session_id_ = session_id;
  next_imu_frame_s_ = -1e300;  // the clock restarted
  hub_.forget(KeptFor::session);
  hub_.publish_kept(KeptFor::session, "session", WatchClass::session,
                    frame_text(session_json(session_id, "running", 0.0)));
  // The session's detector starts anew, at rest (session_stages.cpp): said at once, so
  // that a client (a late joiner too) shows the phase the session is in before its first
  // change. Confidence 1: rest here is the start's, not a detection.
  hub_.publish_kept(KeptFor::session, "phase", WatchClass::phase,
                    frame_text(phase_change_json(0.0, 0.0, phase_, ExercisePhase::rest, 1.0)));
  phase_ = ExercisePhase::rest;
}

void WatchSink::session_resumed(const ResumedSession& r) {
  session_id_ = r.session_id;
  next_imu_frame_s_ = -1e300;
  hub_.forget(KeptFor::session);
  hub_.publish_kept(KeptFor::session, "session", WatchClass::session, frame_text(resumed_session_json(r)));
}

void WatchSink::session_stopped(std::int64_t session_id, double t_s, const std::string&, const SessionResults& results) {
  session_id_.reset();
  for (const FinalModel& m : results.models)
    hub_.publish_kept(KeptFor::session, "model " + m.column, WatchClass::model,
                      frame_text(nlohmann::ordered_json{{"class", "model"},
                                                            {"output", m.column},
                                                            {"t_s", t_s},
                                                            {"state", "final"},
                                                            {"model", final_model_json(m)}}));
  hub_.publish_kept(KeptFor::session, "session", WatchClass::session,
                    frame_text(session_json(session_id, "stopped", t_s)));
}

void WatchSink::marker(double t_s, const std::string& text) {
  nlohmann::ordered_json frame{{"class", kMarkerClass}, {"t_s", t_s}};
  frame["text"] = text;
  hub_.publish(WatchClass::marker, frame_text(frame));
}

void WatchSink::calibration(const api::ProcedureStatus& status) {
  hub_.publish_kept(KeptFor::daemon, "calibration", WatchClass::calibration,
                    frame_text(api::procedure_frame_json(status)));
}

void WatchSink::device_status(double, const DeviceStatusInput& status) {
  hub_.publish_kept(KeptFor::daemon, "status " + status.device, WatchClass::status,
                    frame_text(device_status_json(status.device, status.state, status.detail)));
}

}  // namespace physiod::daemon::session
