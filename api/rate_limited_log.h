// At most one log line per interval for a kind of event that a client can repeat at will
// (a refused request): the log stays readable and the disk safe under a flood, and the
// lines that were held back are counted into the next one written.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>

namespace physiod::api {

class RateLimitedLog {
 public:
  using Clock = std::chrono::steady_clock;
  explicit RateLimitedLog(Clock::duration interval) : interval_(interval) {}

  // When a line may be written at `now`: the number of events held back since the last
  // line written; nullopt when this one is held back (and counted).
  std::optional<std::uint64_t> admit(Clock::time_point now);

 private:
  std::mutex mutex_;  // connections share one; cheap next to a log line
  Clock::duration interval_;
  std::optional<Clock::time_point> last_written_;
  std::uint64_t held_back_ = 0;
};

}  // namespace physiod::api
