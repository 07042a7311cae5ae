// The log line limiter (see rate_limited_log.h).
#include "api/rate_limited_log.h"

namespace physiod::api {

std::optional<std::uint64_t> RateLimitedLog::admit(Clock::time_point now) {
  const std::lock_guard lock(mutex_);
  if (last_written_ && now - *last_written_ < interval_) {
    ++held_back_;
    return std::nullopt;
  }
  last_written_ = now;
  const std::uint64_t held = held_back_;
  held_back_ = 0;
  return held;
}

}  // namespace physiod::api
