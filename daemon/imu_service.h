// The ankle IMU inside physiod: a thread that opens the ICM-20948 stream
// (drivers/imu/imu_stream.h: the driver, its bus and its data-ready line, polled on this
// thread's loop) and runs it, and in --simulate mode feeds the device model the simulated
// athlete's ankle (simulated_ankle.h; without an athlete, first builds the open-loop one). A bus or line that
// cannot be opened (a missing /dev/i2c-N, a GPIO line in use) is retried every
// kReopenInterval with the reason in the status, so a gateway that boots before its
// i2c-dev module loads still comes up. It drives the device and nothing else: each
// step's samples and every state change go to the session pipeline
// (session/session_pipeline.h) as typed inputs, which runs the phase detector and the
// rest; the driver's state and counters are kept for the health endpoint and state
// changes are logged. An exception in the thread is caught at its boundary
// (device_thread.h): logged, counted, and the stream reopened.
// Stops within kStepWait of destruction.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "api/fault_counters.h"
#include "daemon/log.h"
#include "daemon/session/input_queue.h"
#include "daemon/simulated_athlete.h"
#include "daemon/simulated_hand.h"
#include "drivers/device_state.h"
#include "drivers/imu/icm20948/icm20948.h"
#include "drivers/imu/imu_stream.h"

namespace physiod::daemon {

// A bus drop the simulated IMU goes through (--simulate-bus-drop): from at_s for for_s,
// seconds of the service's clock from its start, every transfer times out.
struct SimulatedBusDrop {
  double at_s = 0.0;
  double for_s = 0.0;
};

struct ImuServiceOptions {
  drivers::imu::ImuStreamOptions stream;  // `simulate` left empty: filled here when simulated
  bool simulated = false;                 // the device model, fed the athlete's ankle, or
                                          // simulated_ankle_motion() when there is no athlete
  std::shared_ptr<SimulatedAthlete> athlete;  // simulated: the closed-loop athlete whose ankle it wears
  session::InputQueue* pipeline = nullptr;  // where the samples and states go; none: nowhere
  std::optional<SimulatedBusDrop> bus_drop;  // simulated only
  // Simulated: the sensor's errors and the hand that can hold the IMU in a pose (for a
  // calibration); none: the ankle's motion as it is.
  std::shared_ptr<SimulatedHand> hand;
};

class ImuService {
 public:
  ImuService(ImuServiceOptions options, Logger& log, api::FaultCounters& faults);
  ~ImuService();
  ImuService(const ImuService&) = delete;
  ImuService& operator=(const ImuService&) = delete;

  // The driver's state, what it says, and its counters, for the health endpoint.
  drivers::DeviceStatus status() const;

  static constexpr std::chrono::milliseconds kStepWait{20};
  static constexpr std::chrono::seconds kReopenInterval{5};

 private:
  void run(std::stop_token stop);
  void run_once(std::stop_token stop);
  void publish(drivers::DeviceState state, std::string detail);
  void run_stream(std::stop_token stop, drivers::imu::ImuStream& stream);

  const ImuServiceOptions options_;
  Logger& log_;
  api::FaultCounters& faults_;
  mutable std::mutex mutex_;  // guards what follows
  drivers::DeviceState state_ = drivers::DeviceState::not_started;
  std::string detail_;
  drivers::imu::Icm20948Counters counters_;
  const std::int64_t start_ns_ = options_.stream.clock.now_ns();  // the bus drop's time 0
  bool bus_stuck_ = false;                                        // the IMU thread's only
  std::jthread thread_;  // last: starts after everything above exists
};

}  // namespace physiod::daemon
