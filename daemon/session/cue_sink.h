// The protocol's cues to whoever carries them out besides the coach: in physiod
// --simulate, the simulated athlete (daemon/simulated_athlete.h), who obeys them after a
// reaction time, so that a simulated session runs the protocol's loop closed; and the
// session's start, when the athlete is told to stand for the rest baseline. Every other
// result is ignored. Called on the pipeline's thread; the listener returns at once.
#pragma once

#include "daemon/cue_listener.h"
#include "daemon/session/pipeline_sink.h"

namespace physiod::daemon::session {

class CueSink final : public PipelineSink {
 public:
  explicit CueSink(CueListener& listener) : listener_(listener) {}

  void imu_sample(double, const drivers::imu::ImuSample&, const drivers::imu::ImuSample&) override {}
  void stride(const phase::StrideEvent&) override {}
  void phase_change(const phase::PhaseChange&) override {}
  void breath(double, const signal::BreathRecord&, const BreathCleaning&) override {}
  void device_status(double, const DeviceStatusInput&) override {}
  void protocol_event(const protocol::ProtocolEvent& e) override {
    if (e.kind == protocol::EventKind::cue) listener_.cue(e.cue);
    // A session opens with the rest baseline (controller.h): the coach has the athlete
    // stand, which to the athlete is what a stop is.
    if (e.kind == protocol::EventKind::session_started) listener_.cue(protocol::Cue::stop);
  }
  void zone(const ZoneReport&) override {}
  void model_snapshot(const LiveSnapshot&) override {}
  void session_started(std::int64_t, std::int64_t, double) override {}
  void session_stopped(std::int64_t, double, const std::string&, const SessionResults&) override {}
  // After a restart the athlete is told again the last cue the coach gave.
  void session_resumed(const ResumedSession& r) override { listener_.cue(r.standing_cue); }
  void marker(double, const std::string&) override {}

 private:
  CueListener& listener_;
};

}  // namespace physiod::daemon::session
