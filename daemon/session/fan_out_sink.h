// One result to every sink, in the order given (gpsd's all_reports): the pipeline has
// one sink, the daemon hands it this with the watch and the store behind.
#pragma once

#include <vector>

#include "daemon/session/pipeline_sink.h"

namespace physiod::daemon::session {

class FanOutSink final : public PipelineSink {
 public:
  explicit FanOutSink(std::vector<PipelineSink*> sinks) : sinks_(std::move(sinks)) {}

  void imu_sample(double t_s, const drivers::imu::ImuSample& raw, const drivers::imu::ImuSample& calibrated) override {
    each(&PipelineSink::imu_sample, t_s, raw, calibrated);
  }
  void stride(const phase::StrideEvent& s) override { each(&PipelineSink::stride, s); }
  void phase_change(const phase::PhaseChange& c) override { each(&PipelineSink::phase_change, c); }
  void breath(double t_s, const signal::BreathRecord& b, const BreathCleaning& c) override {
    each(&PipelineSink::breath, t_s, b, c);
  }
  void device_status(double t_s, const DeviceStatusInput& s) override { each(&PipelineSink::device_status, t_s, s); }
  void protocol_event(const protocol::ProtocolEvent& e) override { each(&PipelineSink::protocol_event, e); }
  void zone(const ZoneReport& z) override { each(&PipelineSink::zone, z); }
  void model_snapshot(const LiveSnapshot& s) override { each(&PipelineSink::model_snapshot, s); }
  void session_started(std::int64_t id, std::int64_t t0_ns, double imu_rate_hz) override {
    each(&PipelineSink::session_started, id, t0_ns, imu_rate_hz);
  }
  void session_stopped(std::int64_t id, double t_s, const std::string& ended_utc, const SessionResults& r) override {
    each(&PipelineSink::session_stopped, id, t_s, ended_utc, r);
  }
  void session_resumed(const ResumedSession& r) override { each(&PipelineSink::session_resumed, r); }
  void marker(double t_s, const std::string& text) override { each(&PipelineSink::marker, t_s, text); }

 private:
  template <class F, class... A>
  void each(F f, const A&... a) {
    for (PipelineSink* s : sinks_) (s->*f)(a...);
  }
  std::vector<PipelineSink*> sinks_;
};

}  // namespace physiod::daemon::session
