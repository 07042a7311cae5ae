// A data-ready line made of a timer, for an IMU whose INT pin is not wired: a timerfd
// (timerfd_create(2), CLOCK_MONOTONIC) armed at the output data rate, readable when one
// or more periods have passed. Edge n is at t0 + n * period exactly (t0: when the line
// was made; the timer is armed on that absolute grid and the kernel counts every
// expiration), so consecutive reads continue the grid and no edge falls between them.
// More expirations than `max_edges_per_read` in one read return the newest ones and
// count the rest in `missed`.
//
// Thread-compatible: one owner thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "drivers/gpio/data_ready_line.h"

namespace physiod::drivers::gpio {

struct TimerLineOptions {
  double rate_hz = 0;                  // > 0 and at most 1 MHz; the period is 1e9 / rate_hz ns, rounded
  std::size_t max_edges_per_read = 256;  // >= 1: a stalled reader gets at most this many back
};

class TimerLine;
struct TimerLineOpened {
  std::unique_ptr<TimerLine> line;  // empty when the rate is out of range or timerfd failed
  std::string message;
};
TimerLineOpened make_timer_line(const TimerLineOptions& options);

class TimerLine final : public DataReadyLine {
 public:
  ~TimerLine() override;
  TimerLine(const TimerLine&) = delete;
  TimerLine& operator=(const TimerLine&) = delete;

  int fd() const override { return fd_; }
  EdgeRead read_edges() override;
  std::string_view name() const override { return name_; }  // "timer 1125 Hz"

  std::int64_t period_ns() const { return period_ns_; }
  std::int64_t origin_ns() const { return origin_ns_; }  // t0 (CLOCK_MONOTONIC): edge n is at t0 + n * period

 private:
  friend TimerLineOpened make_timer_line(const TimerLineOptions& options);
  TimerLine(int fd, std::int64_t period_ns, std::int64_t origin_ns, std::size_t cap, std::string name)
      : fd_(fd), period_ns_(period_ns), origin_ns_(origin_ns), cap_(cap), name_(std::move(name)) {}

  const int fd_;
  const std::int64_t period_ns_;
  const std::int64_t origin_ns_;
  const std::size_t cap_;
  const std::string name_;
  std::uint64_t expirations_ = 0;  // since t0: the index of the last edge returned
};

}  // namespace physiod::drivers::gpio
