// The IMU's thread in physiod (see imu_service.h).
#include "daemon/imu_service.h"

#include <future>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "daemon/device_thread.h"
#include "daemon/simulated_ankle.h"
#include "model/text/number_format.h"

namespace physiod::daemon {

namespace imu = drivers::imu;
using drivers::DeviceState;

namespace {

DeviceState device_state_of(imu::Icm20948::State s) {
  switch (s) {
    case imu::Icm20948::State::not_started: return DeviceState::not_started;
    case imu::Icm20948::State::waiting_reset:
    case imu::Icm20948::State::configuring: return DeviceState::connecting;
    case imu::Icm20948::State::streaming: return DeviceState::streaming;
    case imu::Icm20948::State::backoff: return DeviceState::reconnecting;
    case imu::Icm20948::State::failed: return DeviceState::failed;
  }
  return DeviceState::failed;
}

}  // namespace

ImuService::ImuService(ImuServiceOptions options, Logger& log, api::FaultCounters& faults)
    : options_(std::move(options)), log_(log), faults_(faults), thread_([this](std::stop_token stop) { run(stop); }) {}

ImuService::~ImuService() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
}

void ImuService::publish(DeviceState state, std::string detail) {
  bool changed = false;
  {
    std::lock_guard lock(mutex_);
    changed = state != state_ || detail != detail_;
    state_ = state;
    detail_ = std::move(detail);
  }
  if (changed && options_.pipeline)
    options_.pipeline->push(session::DeviceStatusInput{"imu", state, detail_, options_.stream.clock.now_ns()});
  if (changed) {
    const LogLevel level =
        state == DeviceState::reconnecting || state == DeviceState::failed ? LogLevel::warning : LogLevel::info;
    log_.log(level, "physiod: imu " + std::string(drivers::to_string(state)) + ": " + detail_);
  }
}

void ImuService::run(std::stop_token stop) {
  run_device_thread(stop, "imu", log_, faults_, [this](std::stop_token s) { run_once(s); });
}

void ImuService::run_once(std::stop_token stop) {
  imu::ImuStreamOptions stream_options = options_.stream;
  // The driver keeps probing a device that is absent or not (yet) an ICM-20948: a
  // daemon waits for its sensor, unlike `physio imu-read`, which says so and exits.
  stream_options.driver.fail_on_first_probe = false;
  if (options_.simulated && options_.athlete) {
    stream_options.simulate = athlete_ankle_motion(options_.athlete);  // made online: nothing to wait for
  } else if (options_.simulated) {
    publish(DeviceState::connecting, "simulating the stair-session ankle");
    // The simulation takes about 0.15 s here, several seconds under the sanitizers: it
    // runs on a thread of its own, so that a stop request meanwhile is answered within
    // kStepWait. That thread is pure computation and shares nothing but its result, so it
    // is detached: should the service go first, the result is dropped with the promise.
    auto promise = std::make_shared<std::promise<SimulatedAnkleMotion>>();
    std::future<SimulatedAnkleMotion> simulated = promise->get_future();
    std::thread([promise] {
      try {
        promise->set_value(simulated_ankle_motion());
      } catch (...) {  // handed to the IMU thread, whose boundary reports it
        promise->set_exception(std::current_exception());
      }
    }).detach();
    while (simulated.wait_for(kStepWait) != std::future_status::ready)
      if (stop.stop_requested()) return;
    SimulatedAnkleMotion ankle = simulated.get();
    if (!ankle.motion) {
      publish(DeviceState::failed, ankle.message);
      return;
    }
    stream_options.simulate = std::move(ankle.motion);
  }
  if (stream_options.simulate && options_.hand) stream_options.simulate = options_.hand->wear(std::move(*stream_options.simulate));

  while (!stop.stop_requested()) {
    imu::ImuStreamOpened opened = imu::open_imu_stream(stream_options);
    if (!opened.stream) {
      publish(DeviceState::reconnecting, opened.message + "; retrying in " +
                                             std::to_string(kReopenInterval.count()) + " s");
      sleep_unless_stopped(stop, kReopenInterval);
      continue;
    }
    run_stream(stop, *opened.stream);
  }
}

void ImuService::run_stream(std::stop_token stop, imu::ImuStream& stream) {
  const std::string where = stream.data_ready_name();
  std::optional<imu::Icm20948::State> shown_state;  // what the last status line was made from
  std::string shown_message;
  std::vector<imu::ImuSample> samples;
  while (!stop.stop_requested()) {
    samples.clear();
    if (!stream.step(std::chrono::nanoseconds(kStepWait).count(), samples)) {
      publish(DeviceState::reconnecting, "data-ready line " + where + ": " + std::string(stream.error()));
      return;
    }
    if (options_.pipeline && !samples.empty()) {
      session::ImuBatch batch{std::move(samples), stream.driver().odr_hz()};
      options_.pipeline->push(std::move(batch));
      samples = {};
    }
    if (options_.bus_drop && stream.simulated()) {
      const double t_s = static_cast<double>(options_.stream.clock.now_ns() - start_ns_) * 1e-9;
      const bool stuck = t_s >= options_.bus_drop->at_s && t_s < options_.bus_drop->at_s + options_.bus_drop->for_s;
      if (stuck != bus_stuck_ && stream.set_simulated_bus_stuck(stuck)) {
        bus_stuck_ = stuck;
        log_.warning(std::string("physiod: simulated IMU bus ") + (stuck ? "stuck (a bus drop)" : "released"));
      }
    }
    const imu::Icm20948& driver = stream.driver();
    // The status line only when the driver's state or message changed (not every step).
    if (driver.state() != shown_state || driver.status_message() != shown_message) {
      shown_state = driver.state();
      shown_message = std::string(driver.status_message());
      std::string detail = shown_message;
      if (shown_state == imu::Icm20948::State::streaming) {
        detail = "ICM-20948 at " + text::fixed(driver.odr_hz(), 1) + " Hz (" + (driver.fifo_mode() ? "FIFO" : "direct") +
                 "), data-ready " + where;
      }
      publish(device_state_of(*shown_state), std::move(detail));
    }
    std::lock_guard lock(mutex_);
    counters_ = driver.counters();
  }
}

drivers::DeviceStatus ImuService::status() const {
  std::lock_guard lock(mutex_);
  const imu::Icm20948Counters& c = counters_;
  std::string detail = detail_ + "; " + std::to_string(c.samples) + " samples, " + std::to_string(c.mag_samples) +
                       " magnetometer, " + std::to_string(c.transfer_errors) + " transfer errors, " +
                       std::to_string(c.resets) + " resets, " + std::to_string(c.missed_edges) + " missed edges, " +
                       std::to_string(c.fifo_overflows) + " FIFO overflows";
  return {"imu", options_.simulated ? drivers::DeviceSource::simulated : drivers::DeviceSource::hardware, state_,
          detail};
}

}  // namespace physiod::daemon
