// This boot's id and its monotonic clock (see boot_clock.h).
#include "db/boot_clock.h"

#include <time.h>

#include <fstream>

namespace physiod::db {

std::string boot_id() {
  std::ifstream in("/proc/sys/kernel/random/boot_id");
  std::string id;
  std::getline(in, id);
  return in ? id : std::string();
}

std::int64_t boot_monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace physiod::db
