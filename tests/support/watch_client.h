// A WebSocket client of a running physiod's watch (GET /api/v1/watch, DESIGN.md's
// frames), for integration tests: connects and reads frames for a while.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace physiod::test {

// The port of "http://HOST:PORT" or "http://HOST:PORT/".
int port_of(const std::string& url);

class WatchClient {
 public:
  explicit WatchClient(int port);  // connects and shakes hands (5 s at most)
  // Every frame read for `duration` (a frame that is not JSON is a discarded value).
  std::vector<nlohmann::json> read_for(std::chrono::milliseconds duration);
  // Sends one message, as text or binary.
  void send(const std::string& message, bool text = true);
  void close();

 private:
  boost::asio::io_context ioc_;
  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
};

}  // namespace physiod::test
