// The ankle IMU as one source of samples for a loop: the ICM-20948 driver
// (icm20948/icm20948.h) with its bus and its data-ready line, opened together and run
// on the daemon's clock (drivers/monotonic_clock.h: CLOCK_MONOTONIC, or accelerated for a
// simulation). Two setups, one loop:
//  - hardware: /dev/i2c-N through the i2c-dev backend; the INT pin on a libgpiod line
//    when one is named, otherwise a timer at the driver's FIFO read rate (the timer's
//    ticks are not samples, so the driver reads the FIFO and its count);
//  - simulated: the register-level device model (icm20948/icm20948_model.h) on a
//    simulated bus, fed a motion trajectory; a timer at kSimulationStepHz advances the
//    model to now, and the model's INT edges reach the driver through a virtual line,
//    as the pin's would. On an accelerated clock the model makes K times as many samples
//    per wall second; the virtual line's queue grows with them (virtual_line_capacity).
// Used by `physio imu-read` and by physiod's IMU thread (daemon/imu_service.h).
//
// Thread-compatible, not thread-safe: one owner thread calls step().
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/gpio/data_ready_line.h"
#include "drivers/gpio/virtual_line.h"
#include "drivers/i2c/i2c_bus.h"
#include "drivers/i2c/simulated_bus.h"
#include "drivers/imu/icm20948/icm20948.h"
#include "drivers/imu/icm20948/icm20948_model.h"
#include "drivers/imu/imu_sample.h"
#include "drivers/imu/motion.h"
#include "drivers/monotonic_clock.h"

namespace physiod::drivers::imu {

// Model steps per second in simulation: several per sample at 102 Hz, about one at 1125 Hz
// (the FIFO absorbs the rest).
inline constexpr double kSimulationStepHz = 1000.0;

struct ImuStreamOptions {
  std::string bus = "/dev/i2c-1";  // hardware: the i2c-dev node
  std::string drdy;                // hardware: the INT pin as CHIP:LINE; empty: a timer
  Icm20948Config driver;           // address, rate, ranges (edges_are_samples: see stream_driver_config)
  std::optional<MotionTrajectory> simulate;  // set: the device model, fed this motion
  std::string consumer = "physiod";          // the GPIO line's consumer label
  MonotonicClock clock;                      // accelerated only with `simulate` (refused otherwise)
};

// The driver configuration a stream runs: options.driver with edges_are_samples set (the
// model's INT edges, or a named pin, are one edge per sample; a timer's ticks are not),
// and on a scaled clock the FIFO rule and read rate in wall time (see the .cpp).
// Check it with check_config() to refuse a bad one before opening anything.
Icm20948Config stream_driver_config(const ImuStreamOptions& options);

// The simulated INT line's queue: the kernel's 16 events at real time, 16 K on a clock K
// times as fast, so that the queue holds the same wall time of edges (16 sample periods)
// and a thread scheduled late loses what it would lose on the gateway, not more.
std::size_t virtual_line_capacity(double clock_speed);

class ImuStream;
struct ImuStreamOpened {
  std::unique_ptr<ImuStream> stream;  // empty when the bus or the line cannot be opened
  std::string message;                // why, one line naming the device
};
ImuStreamOpened open_imu_stream(ImuStreamOptions options);

class ImuStream {
 public:
  ~ImuStream();
  ImuStream(const ImuStream&) = delete;
  ImuStream& operator=(const ImuStream&) = delete;

  // Waits for the data-ready line up to max_wait_ns (less when the driver is due
  // earlier), then runs the driver and appends the samples read to `out`. false when the
  // line broke (error() says why; the stream cannot go on).
  bool step(std::int64_t max_wait_ns, std::vector<ImuSample>& out);

  const Icm20948& driver() const { return driver_; }
  bool simulated() const { return model_ != nullptr; }
  // Simulated only: the bus stuck (every transfer times out, as with a pulled cable) or
  // released. False, and nothing done, on hardware.
  bool set_simulated_bus_stuck(bool stuck);
  std::string data_ready_name() const;  // "gpiochip0:17", "timer 100 Hz", "virtual (model INT)"
  std::string_view error() const { return error_; }

 private:
  friend ImuStreamOpened open_imu_stream(ImuStreamOptions options);
  ImuStream(std::unique_ptr<Icm20948Model> model, std::unique_ptr<i2c::I2cBus> bus, const Icm20948Config& config,
            MonotonicClock clock);

  std::unique_ptr<Icm20948Model> model_;  // simulated only; before the bus that points at it
  std::unique_ptr<i2c::I2cBus> bus_;
  i2c::SimulatedBus* simulated_bus_ = nullptr;  // bus_, when simulated
  Icm20948 driver_;                        // holds a reference to *bus_
  std::unique_ptr<gpio::VirtualLine> model_int_;  // simulated: the model's INT pin
  std::unique_ptr<gpio::DataReadyLine> line_;     // what step() polls
  MonotonicClock clock_;
  std::string error_;
};

}  // namespace physiod::drivers::imu
