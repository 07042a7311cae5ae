// The simulated I2C bus (see simulated_bus.h).
#include "drivers/i2c/simulated_bus.h"

#include <string>


namespace physiod::drivers::i2c {

I2cStatus SimulatedBus::attach(std::uint8_t address, I2cDevice& device) {
  if (!is_device_address(address))
    return {I2cError::invalid, "simulated bus: " + address_text(address) + " is not a 7-bit device address (0x03..0x77)"};
  if (!devices_.emplace(address, &device).second)
    return {I2cError::invalid, "simulated bus: a device is already attached at " + address_text(address)};
  return {};
}

void SimulatedBus::detach(std::uint8_t address) { devices_.erase(address); }

void SimulatedBus::fail_next(int count, I2cError error) {
  fail_count_ = count > 0 ? count : 0;
  fail_error_ = error;
}

I2cStatus SimulatedBus::write_read(std::uint8_t address, std::span<const std::uint8_t> out,
                                   std::span<std::uint8_t> in) {
  I2cStatus status = transfer(address, out, in, true);
  counters_.count(status, out.size(), in.size());
  return status;
}

I2cStatus SimulatedBus::write(std::uint8_t address, std::span<const std::uint8_t> out) {
  I2cStatus status = transfer(address, out, {}, false);
  counters_.count(status, out.size(), 0);
  return status;
}

I2cStatus SimulatedBus::transfer(std::uint8_t address, std::span<const std::uint8_t> out,
                                 std::span<std::uint8_t> in, bool combined) {
  if (!is_device_address(address))
    return {I2cError::invalid, "simulated bus: " + address_text(address) + " is not a 7-bit device address (0x03..0x77)"};
  if (out.empty() || (combined && in.empty()))
    return {I2cError::invalid, "simulated bus " + address_text(address) + ": empty transfer"};
  if (stuck_) return {I2cError::timeout, "simulated bus: stuck (SDA held low)"};
  if (fail_count_ > 0) {
    --fail_count_;
    return {fail_error_, "simulated bus " + address_text(address) + ": injected " + std::string(to_string(fail_error_))};
  }
  const auto it = devices_.find(address);
  if (it == devices_.end()) return {I2cError::no_ack, "no device at " + address_text(address)};
  I2cDevice& device = *it->second;
  if (I2cStatus st = device.on_write(out); !st) return st;
  if (combined) {
    if (I2cStatus st = device.on_read(in); !st) return st;
  }
  return {};
}

}  // namespace physiod::drivers::i2c
