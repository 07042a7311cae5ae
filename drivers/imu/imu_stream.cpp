// The IMU stream: driver, bus and data-ready line run together in real time (see
// imu_stream.h).
#include "drivers/imu/imu_stream.h"

#include <poll.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "drivers/gpio/gpiod_line.h"
#include "drivers/gpio/timer_line.h"
#include "drivers/i2c/linux_i2c_bus.h"

namespace physiod::drivers::imu {

std::size_t virtual_line_capacity(double clock_speed) {
  constexpr double kKernelEvents = 16;  // gpiolib-cdev's per-line event FIFO (v1 uAPI)
  return static_cast<std::size_t>(std::ceil(kKernelEvents * std::max(1.0, clock_speed)));
}

Icm20948Config stream_driver_config(const ImuStreamOptions& options) {
  Icm20948Config config = options.driver;
  config.edges_are_samples = options.simulate.has_value() || !options.drdy.empty();
  // The FIFO-or-direct rule and the FIFO's read rate are about how often this thread must
  // run, which is wall time: on a clock K times as fast, a 102-Hz stream has 2046 edges a
  // wall second, more than the 1-ms simulation step can take one by one (direct mode would
  // read one sample per step and skip the rest), so both are divided by K.
  config.fifo_above_hz = options.driver.fifo_above_hz / options.clock.speed();
  config.fifo_read_hz = options.driver.fifo_read_hz / options.clock.speed();
  // Likewise the stall watch and the configuration re-check: a thread preempted for 10 ms
  // is no stalled chip, whatever the clock's speed.
  const double speed = options.clock.speed();
  config.stall_ns = std::llround(static_cast<double>(options.driver.stall_ns) * speed);
  config.check_interval_ns = std::llround(static_cast<double>(options.driver.check_interval_ns) * speed);
  return config;
}

ImuStreamOpened open_imu_stream(ImuStreamOptions options) {
  const Icm20948Config config = stream_driver_config(options);
  if (const std::string why = check_config(config); !why.empty()) return {nullptr, "IMU configuration: " + why};
  if (options.clock.speed() != 1.0 && !options.simulate)
    return {nullptr, "IMU: an accelerated clock needs the simulated device (hardware runs in real time)"};

  std::unique_ptr<Icm20948Model> model;
  std::unique_ptr<i2c::I2cBus> bus;
  i2c::SimulatedBus* simulated_bus = nullptr;
  if (options.simulate) {
    Icm20948ModelOptions mo;
    mo.start_ns = options.clock.now_ns();
    model = std::make_unique<Icm20948Model>(std::move(*options.simulate), mo);
    auto simulated = std::make_unique<i2c::SimulatedBus>();
    if (const i2c::I2cStatus st = simulated->attach(config.address, *model); !st) return {nullptr, st.message};
    simulated_bus = simulated.get();
    bus = std::move(simulated);
  } else {
    i2c::LinuxI2cBusOpened opened = i2c::open_linux_i2c_bus(options.bus);
    if (!opened.bus) return {nullptr, opened.message};
    bus = std::move(opened.bus);
  }
  std::unique_ptr<ImuStream> stream(new ImuStream(std::move(model), std::move(bus), config, options.clock));
  stream->simulated_bus_ = simulated_bus;

  if (stream->model_) {
    gpio::VirtualLineOpened v =
        gpio::make_virtual_line({virtual_line_capacity(options.clock.speed())});
    if (!v.line) return {nullptr, v.message};
    stream->model_int_ = std::move(v.line);
    stream->model_->set_data_ready_callback([pin = stream->model_int_.get()](std::int64_t t_ns) { pin->raise(t_ns); });
    gpio::TimerLineOpened t = gpio::make_timer_line({kSimulationStepHz});
    if (!t.line) return {nullptr, t.message};
    stream->line_ = std::move(t.line);
  } else if (!options.drdy.empty()) {
    gpio::GpiodLineOpened g = gpio::open_gpiod_line(options.drdy, options.consumer);
    if (!g.line) return {nullptr, g.message};
    stream->line_ = std::move(g.line);
  } else {
    gpio::TimerLineOpened t = gpio::make_timer_line({stream->driver_.read_rate_hz()});
    if (!t.line) return {nullptr, t.message};
    stream->line_ = std::move(t.line);
  }
  return {std::move(stream), {}};
}

ImuStream::ImuStream(std::unique_ptr<Icm20948Model> model, std::unique_ptr<i2c::I2cBus> bus,
                     const Icm20948Config& config, MonotonicClock clock)
    : model_(std::move(model)), bus_(std::move(bus)), driver_(*bus_, config), clock_(clock) {}

ImuStream::~ImuStream() {
  // The model's callback points at the virtual line: cut it before the line goes.
  if (model_) model_->set_data_ready_callback({});
}

bool ImuStream::set_simulated_bus_stuck(bool stuck) {
  if (!simulated_bus_) return false;
  if (stuck)
    simulated_bus_->stick_bus();
  else
    simulated_bus_->release_bus();
  return true;
}

std::string ImuStream::data_ready_name() const {
  if (model_) return "virtual (model INT), " + std::string(line_->name()) + " steps";
  return std::string(line_->name());
}

bool ImuStream::step(std::int64_t max_wait_ns, std::vector<ImuSample>& out) {
  const std::int64_t before = clock_.now_ns();
  const std::int64_t due = driver_.next_poll_ns();
  // max_wait_ns is wall time (the caller's stop latency); the driver's due time is on the clock.
  const std::int64_t wait_ns = due <= before ? 0 : std::min(clock_.wall_span_ns(due - before), max_wait_ns);
  pollfd p{line_->fd(), POLLIN, 0};
  ::poll(&p, 1, static_cast<int>((wait_ns + 999'999) / 1'000'000));
  gpio::EdgeRead edges = line_->read_edges();
  if (!edges.error.empty()) {
    error_ = edges.error;
    return false;
  }
  const std::int64_t now = clock_.now_ns();
  if (model_) {
    model_->advance_to(now);
    edges = model_int_->read_edges();  // the model's INT edges up to now
  }
  driver_.poll(now);
  driver_.on_data_ready(edges.edges, edges.missed, now, out);
  driver_.poll(now);
  return true;
}

}  // namespace physiod::drivers::imu
