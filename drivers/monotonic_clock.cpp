// The daemon's monotonic clock (see monotonic_clock.h).
#include "drivers/monotonic_clock.h"

#include <time.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace physiod::drivers {

std::int64_t monotonic_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

MonotonicClock MonotonicClock::scaled(double speed) {
  if (!(std::isfinite(speed) && speed > 0.0))
    throw std::invalid_argument("clock speed must be a finite number > 0 (got " + std::to_string(speed) + ")");
  return MonotonicClock(speed, monotonic_now_ns());
}

std::int64_t MonotonicClock::now_ns() const {
  const std::int64_t wall = monotonic_now_ns();
  if (speed_ == 1.0) return wall;
  // Exact in a double for 100 days of scaled time (< 2^53 ns); monotonic because scaling
  // and rounding are.
  return origin_ns_ + std::llround(static_cast<double>(wall - origin_ns_) * speed_);
}

std::int64_t MonotonicClock::wall_span_ns(std::int64_t clock_span_ns) const {
  if (speed_ == 1.0 || clock_span_ns <= 0) return clock_span_ns;
  return static_cast<std::int64_t>(std::ceil(static_cast<double>(clock_span_ns) / speed_));
}

}  // namespace physiod::drivers
