// What the HTTP server is configured with: limits and where it reports.
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>

#include "api/fault_counters.h"
#include "api/rate_limited_log.h"

namespace physiod::api {

// priority: syslog level (3 error, 4 warning, 6 info, 7 debug).
using LogSink = std::function<void(int priority, std::string_view message)>;

// Refused requests (401) are logged with the peer at most this often; the others are
// counted into the next line.
inline constexpr std::chrono::seconds kRefusalLogInterval{1};

struct ServerOptions {
  std::uint64_t body_limit_bytes = 1 << 20;      // larger bodies get 413
  std::uint32_t header_limit_bytes = 16 << 10;   // larger headers get 431
  std::chrono::seconds idle_timeout{30};
  // A watch client none of whose queued bytes could be written for this long (it stopped
  // reading, its window is shut) is closed, as issue 15 asks (10 s); its frames are not
  // held for it meanwhile beyond its bounded queue (watch_session.h).
  std::chrono::milliseconds watch_stall_timeout{std::chrono::seconds(10)};
  // Where the routes run (route(), streamed_route() and a streamed download's pieces: every
  // Backend call), one at a time: the daemon's backend thread (daemon/backend_thread.h), so
  // that an export reading the store never holds up the event loop, which writes the
  // watch's frames. Empty: on the connection's own executor (the unit tests).
  boost::asio::any_io_executor backend;
  // Where re-fits run (router.h is_refit_request): threads of their own, at least two, so
  // that a re-fit computing for seconds holds up neither the other routes nor a second
  // re-fit's 429. Empty: the backend's executor.
  boost::asio::any_io_executor refit;
  LogSink log = [](int, std::string_view) {};
  // Where the connections count what they caught (shared with health).
  std::shared_ptr<FaultCounters> faults = std::make_shared<FaultCounters>();
  // Shared by every connection, so that the limit holds for the server, not per client.
  std::shared_ptr<RateLimitedLog> refusal_log = std::make_shared<RateLimitedLog>(kRefusalLogInterval);
};

}  // namespace physiod::api
