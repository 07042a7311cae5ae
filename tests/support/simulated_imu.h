// An ICM-20948 model on a simulated I2C bus, read by the real driver: for the tests (and
// the session cost study, bench/session_cost_study.cpp) that run a motion (the simulated
// ankle, the simulated athlete) through the chip and the driver into the phase detector.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <vector>

#include "drivers/i2c/simulated_bus.h"
#include "drivers/imu/icm20948/icm20948.h"
#include "drivers/imu/icm20948/icm20948_model.h"
#include "model/phase/phase_detector.h"

namespace physiod::test {

struct SimulatedImu {
  explicit SimulatedImu(drivers::imu::MotionTrajectory motion, double rate_hz = 100.0) : model(std::move(motion)) {
    if (!bus.attach(drivers::imu::kIcm20948AddressAd0Low, model)) throw std::runtime_error("cannot attach the chip model");
    drivers::imu::Icm20948Config config;
    config.rate_hz = rate_hz;
    driver.emplace(bus, config);
    model.set_data_ready_callback([this](std::int64_t t) { edges.push_back({t}); });
  }
  SimulatedImu(const SimulatedImu&) = delete;
  SimulatedImu& operator=(const SimulatedImu&) = delete;

  // The chip to now_ns, then one step of the driver: what it read goes to `samples`.
  void step(std::int64_t now_ns) {
    model.advance_to(now_ns);
    driver->poll(now_ns);
    driver->on_data_ready(edges, 0, now_ns, samples);
    edges.clear();
  }

  // The phase detector run over every sample read, at the driver's data rate.
  phase::PhaseTrack detect() const {
    std::vector<phase::ImuSample> fed;
    fed.reserve(samples.size());
    for (const drivers::imu::ImuSample& s : samples)
      fed.push_back({static_cast<double>(s.t_ns) / 1e9, s.accel_mps2, s.gyro_rps, s.mag_uT});
    phase::PhaseDetectorOptions options;
    options.rate_hz = driver->odr_hz();
    return phase::detect_phases(fed, options);
  }

  drivers::imu::Icm20948Model model;
  drivers::i2c::SimulatedBus bus;
  std::optional<drivers::imu::Icm20948> driver;  // made once the chip is on the bus
  std::vector<drivers::gpio::Edge> edges;
  std::vector<drivers::imu::ImuSample> samples;
};

}  // namespace physiod::test
