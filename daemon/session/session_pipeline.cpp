// The session pipeline's thread (see session_pipeline.h).
#include "daemon/session/session_pipeline.h"

#include <cmath>
#include <utility>

#include "daemon/device_thread.h"

namespace physiod::daemon::session {

SessionPipeline::SessionPipeline(SessionPipelineOptions options, PipelineSink& sink, Logger& log,
                                 api::FaultCounters& faults)
    : options_(std::move(options)),
      log_(log),
      faults_(faults),
      queue_(options_.imu_queue_batches),
      merge_(std::llround(static_cast<double>(std::chrono::nanoseconds(options_.watermark).count()) *
                          options_.clock.speed())),
      stages_(options_.imu_rate_hz, options_.t0_ns, sink, log_),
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
    drain(s);
  });
}

// physiod stops the pipeline after the device services that feed it, so nothing more can
// arrive: waiting out the watermark would order nothing. What is queued and what waits
// behind it go to the stages now, in time order, and the store's last commit (the writer
// stops after the pipeline) holds them: a session stop the API has already answered is
// then stored even when SIGTERM comes within the watermark or the commit interval.
void SessionPipeline::drain(std::stop_token stop) {
  take(std::chrono::milliseconds(0), stop);
  merge_.release_all([this](const MergedInput& m) { stages_.process(m); });
}

// What the queue holds (waiting up to `wait` for something) into the merge.
void SessionPipeline::take(std::chrono::milliseconds wait, std::stop_token stop) {
  inputs_.clear();
  queue_.pop_all(inputs_, wait, stop);
  for (SessionInput& in : inputs_) {
    if (const auto* b = std::get_if<ImuBatch>(&in)) stages_.set_imu_rate(b->rate_hz);
    merge_.add(std::move(in));
  }
}

void SessionPipeline::step(std::stop_token stop) {
  take(kPollWait, stop);
  merge_.release(options_.clock.now_ns(), [this](const MergedInput& m) {
    if (options_.calibration)
      if (const auto* s = std::get_if<drivers::imu::ImuSample>(&m.item)) options_.calibration->feed(*s);
    stages_.process(m);
  });
  if (options_.calibration) options_.calibration->publish_due();
  const StagesStatus st = stages_.status();
  std::lock_guard lock(mutex_);
  status_.late_items = merge_.late_items();
  status_.imu_samples = st.imu_samples;
  status_.breaths = st.breaths;
  status_.phase = st.phase;
  status_.phase_confidence = st.phase_confidence;
}

}  // namespace physiod::daemon::session
