// The data-ready line on a real GPIO: libgpiod v1 (Debian 12's libgpiod 1.6, gpiod.h),
// the line requested for rising-edge events by "physiod". The ICM-20948's INT1 pin is
// push-pull and active high at reset (INT_PIN_CFG, user bank 0 register 0x0F, bits
// INT1_ACTL = 0 and INT1_OPEN = 0; DS-000189 rev 1.3 section 8, register descriptions),
// so a new sample is a rising edge. fd() is the line's event descriptor;
// read_edges() drains it without blocking. Event timestamps are the kernel's, taken in
// the interrupt handler: CLOCK_MONOTONIC on the kernels this runs on (5.7 and later,
// gpiolib-cdev), the same clock as the other backends.
//
// A line is named "CHIP:LINE": the chip as gpiod_chip_open_lookup() takes it (a name
// "gpiochip0", a path "/dev/gpiochip0", a number "0" or a label "pinctrl-bcm2711") and
// the line offset on that chip ("17" for BCM GPIO17 on gpiochip0 of a Raspberry Pi).
//
// Thread-compatible: one owner thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "drivers/gpio/data_ready_line.h"

struct gpiod_chip;
struct gpiod_line;

namespace physiod::drivers::gpio {

struct GpioLineSpec {
  std::string chip;       // as gpiod_chip_open_lookup() takes it
  unsigned int offset = 0;  // line offset on the chip
};

struct GpioLineSpecParsed {
  GpioLineSpec spec;  // meaningful when error is empty
  std::string error;  // non-empty: why the text is not "CHIP:LINE"
};

// Splits at the last ':' (a chip label could hold one, a decimal offset cannot). The
// offset is decimal digits only, below 65536.
GpioLineSpecParsed parse_gpio_line_spec(std::string_view text);

class GpiodLine;
struct GpiodLineOpened {
  std::unique_ptr<GpiodLine> line;  // empty when the open failed
  std::string message;              // why: one line naming the chip, the line and the system error
};

GpiodLineOpened open_gpiod_line(const GpioLineSpec& spec, const std::string& consumer = "physiod");
GpiodLineOpened open_gpiod_line(std::string_view spec, const std::string& consumer = "physiod");

class GpiodLine final : public DataReadyLine {
 public:
  ~GpiodLine() override;
  GpiodLine(const GpiodLine&) = delete;
  GpiodLine& operator=(const GpiodLine&) = delete;

  int fd() const override { return fd_; }
  EdgeRead read_edges() override;
  std::string_view name() const override { return name_; }  // "gpiochip0:17"

 private:
  friend GpiodLineOpened open_gpiod_line(const GpioLineSpec& spec, const std::string& consumer);
  GpiodLine(gpiod_chip* chip, gpiod_line* line, int fd, std::string name)
      : chip_(chip), line_(line), fd_(fd), name_(std::move(name)) {}

  gpiod_chip* const chip_;  // owned: closed (which releases the line) in the destructor
  gpiod_line* const line_;  // owned by chip_
  const int fd_;
  const std::string name_;
};

}  // namespace physiod::drivers::gpio
