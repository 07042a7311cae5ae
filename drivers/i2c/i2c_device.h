// A device on the simulated bus (simulated_bus.h): what a register-mapped chip does with
// the bytes of a transfer. The bus calls begin_write with the bytes after the address of
// a write phase and read for the bytes of a read phase; a combined transfer is
// begin_write followed by read without a STOP between (the register pointer set by the
// write is the one the read starts at). A device model answers like the chip: it may
// refuse (no acknowledge) or stretch (timeout), and it keeps its own registers.
#pragma once

#include <cstdint>
#include <span>

#include "drivers/i2c/i2c_bus.h"

namespace physiod::drivers::i2c {

class I2cDevice {
 public:
  virtual ~I2cDevice() = default;
  virtual I2cStatus on_write(std::span<const std::uint8_t> bytes) = 0;
  virtual I2cStatus on_read(std::span<std::uint8_t> bytes) = 0;
};

}  // namespace physiod::drivers::i2c
