// The session pipeline's thread (see session_pipeline.h).
#include "daemon/session/session_pipeline.h"

#include <utility>

#include "daemon/device_thread.h"
#include "drivers/imu/imu_stream.h"
#include "model/text/number_format.h"

namespace physiod::daemon::session {
namespace {

// The detector for an IMU rate, or none with the reason: it refuses rates below 40 Hz
// (model/phase/phase_detector.h), which the chip can be configured to (down to 4.4 Hz).
std::optional<phase::PhaseDetector> make_detector(double rate_hz, Logger& log) {
  phase::PhaseDetectorOptions o;
  o.rate_hz = rate_hz;
  phase::PhaseDetectorCreated c = phase::PhaseDetector::create(o);
  if (!c.detector) log.warning("physiod: no phase detection at the IMU's " + text::shortest(rate_hz) + " Hz: " + c.message);
  return std::move(c.detector);
}

}  // namespace

SessionPipeline::SessionPipeline(SessionPipelineOptions options, PipelineSink& sink, Logger& log,
                                 api::FaultCounters& faults)
    : options_(std::move(options)),
      sink_(sink),
      log_(log),
      faults_(faults),
      queue_(options_.imu_queue_batches),
      t0_ns_(options_.t0_ns),
      merge_(std::chrono::nanoseconds(options_.watermark).count()),
      rate_hz_(options_.imu_rate_hz),
      detector_(make_detector(rate_hz_, log_)),
      thread_([this](std::stop_token stop) { run(stop); }) {}

SessionPipeline::~SessionPipeline() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
}

PipelineStatus SessionPipeline::status() const {
  std::lock_guard lock(mutex_);
  PipelineStatus s = status_;
  s.dropped_imu_batches = queue_.dropped_imu_batches();
  return s;
}

void SessionPipeline::run(std::stop_token stop) {
  run_device_thread(stop, "session pipeline", log_, faults_, [this](std::stop_token s) {
    while (!s.stop_requested()) step(s);
  });
}

void SessionPipeline::step(std::stop_token stop) {
  inputs_.clear();
  queue_.pop_all(inputs_, kPollWait, stop);
  for (SessionInput& in : inputs_) {
    if (const auto* b = std::get_if<ImuBatch>(&in); b && b->rate_hz > 0.0 && b->rate_hz != rate_hz_) {
      rate_hz_ = b->rate_hz;
      log_.info("physiod: phase detector at the IMU's " + text::shortest(rate_hz_) + " Hz");
      detector_ = make_detector(rate_hz_, log_);
    }
    merge_.add(std::move(in));
  }
  merge_.release(drivers::imu::monotonic_now_ns(), [this](const MergedInput& m) { process(m); });
  std::lock_guard lock(mutex_);
  status_.late_items = merge_.late_items();
  status_.imu_samples = imu_samples_;
  status_.breaths = breaths_;
  if (imu_samples_ > 0 && detector_) {
    status_.phase = detector_->phase();
    status_.phase_confidence = detector_->phase_confidence();
  }
}

void SessionPipeline::process(const MergedInput& m) {
  const double t_s = session_time_s(m.t_ns);
  if (const auto* s = std::get_if<drivers::imu::ImuSample>(&m.item)) {
    feed_imu(t_s, *s);
  } else if (const auto* b = std::get_if<signal::BreathRecord>(&m.item)) {
    sink_.breath(t_s, *b);
    ++breaths_;
  } else if (const auto* st = std::get_if<DeviceStatusInput>(&m.item)) {
    sink_.device_status(t_s, *st);
  } else {
    control(std::get<SessionControl>(m.item), m.t_ns);
  }
}

void SessionPipeline::control(const SessionControl& c, std::int64_t t_ns) {
  if (c.kind == SessionControl::Kind::start) {
    // The session clock restarts at the start, and the athlete starts at rest: a new
    // detector, so nothing of the time before (a warm-up walk) carries into the session.
    t0_ns_ = t_ns;
    detector_ = make_detector(rate_hz_, log_);
    session_id_ = c.session_id;
    log_.info("physiod: session " + std::to_string(c.session_id) + " started");
    sink_.session_started(c.session_id, t0_ns_);
  } else if (session_id_ == c.session_id) {
    sink_.session_stopped(c.session_id, session_time_s(t_ns), c.ended_utc);
    log_.info("physiod: session " + std::to_string(c.session_id) + " stopped");
    session_id_.reset();
  }
}

void SessionPipeline::feed_imu(double t_s, const drivers::imu::ImuSample& s) {
  sink_.imu_sample(t_s, s);
  ++imu_samples_;
  if (!detector_) return;
  const phase::FeedResult r = detector_->feed({t_s, s.accel_mps2, s.gyro_rps, s.mag_uT});
  if (r.stride) sink_.stride(*r.stride);
  if (r.change) {
    const phase::PhaseChange& c = *r.change;
    log_.info("physiod: phase " + std::string(to_string(c.to)) + " (was " + std::string(to_string(c.from)) + ")");
    sink_.phase_change(c);
  }
}

}  // namespace physiod::daemon::session
