// What the HTTP server is configured with: limits and where it reports.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>

#include "api/fault_counters.h"

namespace physiod::api {

// priority: syslog level (3 error, 4 warning, 6 info, 7 debug).
using LogSink = std::function<void(int priority, std::string_view message)>;

struct ServerOptions {
  std::uint64_t body_limit_bytes = 1 << 20;      // larger bodies get 413
  std::uint32_t header_limit_bytes = 16 << 10;   // larger headers get 431
  std::chrono::seconds idle_timeout{30};
  LogSink log = [](int, std::string_view) {};
  // Where the connections count what they caught (shared with health).
  std::shared_ptr<FaultCounters> faults = std::make_shared<FaultCounters>();
};

}  // namespace physiod::api
