// Names of the I2C transfer errors and addresses (i2c_bus.h), as they appear in logs and
// status frames, and the bus counters every backend keeps.
#include "drivers/i2c/i2c_bus.h"

#include <cstdio>

namespace physiod::drivers::i2c {

std::string_view to_string(I2cError e) {
  switch (e) {
    case I2cError::none: return "none";
    case I2cError::no_ack: return "no_ack";
    case I2cError::timeout: return "timeout";
    case I2cError::bus_error: return "bus_error";
    case I2cError::device_gone: return "device_gone";
    case I2cError::unsupported: return "unsupported";
    case I2cError::invalid: return "invalid";
  }
  return "unknown";
}

std::string address_text(std::uint8_t address) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x", address);
  return buf;
}

void I2cCounters::count(const I2cStatus& status, std::size_t written, std::size_t read) {
  ++transfers;
  switch (status.error) {
    case I2cError::none:
      bytes_written += written;
      bytes_read += read;
      break;
    case I2cError::no_ack: ++no_ack; break;
    case I2cError::timeout: ++timeout; break;
    case I2cError::bus_error: ++bus_error; break;
    case I2cError::device_gone: ++device_gone; break;
    case I2cError::unsupported: ++unsupported; break;
    case I2cError::invalid: ++invalid; break;
  }
}

}  // namespace physiod::drivers::i2c
