// A WebSocket client of the watch (see watch_client.h).
#include "tests/support/watch_client.h"

#include <gtest/gtest.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/websocket.hpp>

namespace physiod::test {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;
using Clock = std::chrono::steady_clock;

int port_of(const std::string& url) {
  std::string u = url;
  if (!u.empty() && u.back() == '/') u.pop_back();
  return std::stoi(u.substr(u.rfind(':') + 1));
}

WatchClient::WatchClient(int port, int receive_buffer_bytes) : ws_(ioc_) {
  tcp::socket& socket = beast::get_lowest_layer(ws_).socket();
  socket.open(tcp::v4());
  if (receive_buffer_bytes > 0) socket.set_option(tcp::socket::receive_buffer_size(receive_buffer_bytes));
  socket.connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
  beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(5));
  ws_.handshake("127.0.0.1:" + std::to_string(port), "/api/v1/watch");
}

std::vector<nlohmann::json> WatchClient::read_for(std::chrono::milliseconds duration) {
  std::vector<nlohmann::json> frames;
  const auto end = Clock::now() + duration;
  while (Clock::now() < end) {
    beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(3));
    beast::flat_buffer buffer;
    ws_.read(buffer);
    EXPECT_TRUE(ws_.got_text());
    frames.push_back(nlohmann::json::parse(beast::buffers_to_string(buffer.data()), nullptr, false));
  }
  return frames;
}

std::vector<nlohmann::json> WatchClient::read(std::size_t n) {
  std::vector<nlohmann::json> frames;
  while (frames.size() < n) {
    beast::flat_buffer buffer;
    ws_.read(buffer);
    frames.push_back(nlohmann::json::parse(beast::buffers_to_string(buffer.data()), nullptr, false));
  }
  return frames;
}

std::vector<nlohmann::json> WatchClient::read_until_quiet(std::chrono::milliseconds quiet) {
  // Asynchronous reads: a tcp_stream's timeout applies to those only; on expiry it
  // completes the read with error::timeout and closes the socket.
  std::vector<nlohmann::json> frames;
  for (;;) {
    beast::flat_buffer buffer;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).expires_after(quiet);
    ws_.async_read(buffer, [&](beast::error_code e, std::size_t) { ec = e; });
    ioc_.restart();
    ioc_.run();
    if (ec == beast::error::timeout) return frames;
    if (ec) {
      closed_ = true;
      return frames;
    }
    frames.push_back(nlohmann::json::parse(beast::buffers_to_string(buffer.data()), nullptr, false));
  }
}

void WatchClient::send(const std::string& message, bool text) {
  ws_.text(text);
  ws_.write(boost::asio::buffer(message));
}

void WatchClient::close() { ws_.close(websocket::close_code::normal); }

}  // namespace physiod::test
