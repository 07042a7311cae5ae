// A simulated I2C bus: device models (i2c_device.h) attached at 7-bit addresses, each
// transfer routed to the device at its address, and bus-level faults to inject: the next
// N transfers failing with a given error (a NACK, a timeout, a lost arbitration) and a
// stuck bus (a slave holding SDA low: every transfer times out until released). Used by
// the driver tests and the daemon's --simulate mode. The same transfer checks as the
// i2c-dev backend (linux_i2c_bus.h): a device address 0x03..0x77, non-empty messages.
//
// Thread-compatible, not thread-safe: one owner thread calls everything (the sampling
// thread, or a test).
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string_view>

#include "drivers/i2c/i2c_bus.h"
#include "drivers/i2c/i2c_device.h"

namespace physiod::drivers::i2c {

class SimulatedBus final : public I2cBus {
 public:
  SimulatedBus() = default;
  SimulatedBus(const SimulatedBus&) = delete;
  SimulatedBus& operator=(const SimulatedBus&) = delete;

  // Non-owning: `device` must outlive the bus or be detached first. Refused (invalid)
  // for a reserved address or one already taken.
  I2cStatus attach(std::uint8_t address, I2cDevice& device);
  void detach(std::uint8_t address);  // no-op when nothing is there

  // The next `count` transfers fail with `error` (no_ack, timeout or bus_error; others
  // too, should a test need them) before any device sees them. Replaces what was queued.
  void fail_next(int count, I2cError error);
  // A stuck bus: from now every transfer times out, until release_bus().
  void stick_bus() { stuck_ = true; }
  void release_bus() { stuck_ = false; }
  bool is_stuck() const { return stuck_; }

  I2cStatus write_read(std::uint8_t address, std::span<const std::uint8_t> out, std::span<std::uint8_t> in) override;
  I2cStatus write(std::uint8_t address, std::span<const std::uint8_t> out) override;
  std::string_view name() const override { return "simulated"; }

  const I2cCounters& counters() const { return counters_; }

 private:
  I2cStatus transfer(std::uint8_t address, std::span<const std::uint8_t> out, std::span<std::uint8_t> in,
                     bool combined);

  std::map<std::uint8_t, I2cDevice*> devices_;
  int fail_count_ = 0;
  I2cError fail_error_ = I2cError::none;
  bool stuck_ = false;
  I2cCounters counters_;
};

}  // namespace physiod::drivers::i2c
