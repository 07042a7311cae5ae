// The daemon's one monotonic clock, in ns on CLOCK_MONOTONIC's scale: every device
// timestamp (an IMU sample's data-ready edge, a breath's receive time), every session
// time and every pipeline deadline is read from it.
//
// Real time (speed 1, the default and the only speed with hardware): CLOCK_MONOTONIC
// itself, so that a GPIO line event's kernel timestamp and a sample read now agree.
// Scaled (physiod --simulate --speed K, physio simulate gas --rate K): from its origin
// (the moment it was made) it runs K times as fast as CLOCK_MONOTONIC,
//   now = origin + K (CLOCK_MONOTONIC - origin),
// so that the simulated devices, the session clock and the protocol's timers all see a
// session K times faster than the wall clock. Waits on the wall clock (a poll timeout)
// convert a span of this clock with wall_span_ns().
//
// A value type: copies made from one clock agree for ever (same origin, same speed).
// Thread-safe (immutable; CLOCK_MONOTONIC is read on every call).
#pragma once

#include <cstdint>

namespace physiod::drivers {

// CLOCK_MONOTONIC in ns: the clock of the GPIO line events (gpiod's default event clock).
std::int64_t monotonic_now_ns();

class MonotonicClock {
 public:
  // Real time: CLOCK_MONOTONIC.
  MonotonicClock() = default;
  // `speed` times as fast as CLOCK_MONOTONIC from now on; speed must be finite and > 0
  // (std::invalid_argument otherwise).
  static MonotonicClock scaled(double speed);

  std::int64_t now_ns() const;
  double speed() const { return speed_; }
  // The wall-clock span (ns) that this clock covers in clock_span_ns (rounded up, so a
  // wait for it is never short).
  std::int64_t wall_span_ns(std::int64_t clock_span_ns) const;

 private:
  MonotonicClock(double speed, std::int64_t origin_ns) : speed_(speed), origin_ns_(origin_ns) {}

  double speed_ = 1.0;
  std::int64_t origin_ns_ = 0;
};

}  // namespace physiod::drivers
