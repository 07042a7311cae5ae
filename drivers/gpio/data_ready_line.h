// The IMU's data-ready line: a file descriptor the daemon's event loop polls, readable
// when one or more rising edges have arrived, and the edges' kernel timestamps. Backends:
// libgpiod v1 line events (gpiod_line.h), a timerfd at the output data rate when no line
// is configured (timer_line.h), and a virtual line for tests and the simulator
// (virtual_line.h: an eventfd a device model raises).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace physiod::drivers::gpio {

struct Edge {
  std::int64_t timestamp_ns = 0;  // CLOCK_MONOTONIC (gpiod v1 line events use it too)
};

struct EdgeRead {
  std::vector<Edge> edges;  // oldest first; empty when nothing was pending
  // Edges the backend knows it lost (a timer that expired more than once between reads
  // reports the extra expirations here; gpiod cannot know).
  std::uint64_t missed = 0;
  std::string error;        // non-empty: the line is broken (chip gone); edges may still hold some
};

class DataReadyLine {
 public:
  virtual ~DataReadyLine() = default;
  virtual int fd() const = 0;           // poll() for POLLIN
  virtual EdgeRead read_edges() = 0;    // non-blocking: drains what is pending
  virtual std::string_view name() const = 0;  // "gpiochip0:17", "timer 1125 Hz", "virtual"
};

}  // namespace physiod::drivers::gpio
