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
  // Connects and shakes hands (5 s at most). receive_buffer_bytes > 0: the socket's
  // SO_RCVBUF, set before connecting so that the window it offers stays that small (a
  // client that stops reading then stops the server's writes soon).
  explicit WatchClient(int port, int receive_buffer_bytes = 0);
  // Every frame read for `duration` (a frame that is not JSON is a discarded value).
  std::vector<nlohmann::json> read_for(std::chrono::milliseconds duration);
  // The next `n` frames (blocking: for frames known to come).
  std::vector<nlohmann::json> read(std::size_t n);
  // Every frame until none came for `quiet`, or the server closed the connection
  // (closed() then says so). The connection is of no use after it.
  std::vector<nlohmann::json> read_until_quiet(std::chrono::milliseconds quiet);
  bool closed() const { return closed_; }
  // Sends one message, as text or binary.
  void send(const std::string& message, bool text = true);
  void close();

 private:
  boost::asio::io_context ioc_;
  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  bool closed_ = false;
};

}  // namespace physiod::test
