// One WebSocket watch client (see watch_session.h), on Boost.Beast 1.74's websocket API.
#include "api/watch_session.h"

#include <boost/asio/post.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <exception>

#include "api/json_text.h"
#include "api/watch_commands.h"
#include "api/watch_hub.h"

namespace physiod::api {
namespace beast = boost::beast;
namespace websocket = beast::websocket;

template <class Stream>
WatchSession<Stream>::WatchSession(Stream stream, WatchHub& hub, const ServerOptions& options, std::string peer)
    : ws_(std::move(stream)), hub_(hub), options_(options), peer_(std::move(peer)), stall_timer_(ws_.get_executor()) {}

template <class Stream>
WatchSession<Stream>::~WatchSession() {
  if (joined_) hub_.leave(this);
}

template <class Stream>
template <class Step>
void WatchSession<Stream>::guarded(const char* what, Step&& step) {
  try {
    step();
  } catch (const std::exception& e) {
    options_.faults->count(options_.faults->watch_errors);
    options_.log(3, "watch: " + peer_ + ": " + what + ": " + e.what() + "; connection closed");
    close();
  }
}

template <class Stream>
void WatchSession<Stream>::close() {
  queue_.clear();
  stall_timer_.cancel();
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().close(ignored);
}

template <class Stream>
void WatchSession<Stream>::run(Request upgrade) {
  // The HTTP idle timeout does not apply to a watch: websocket pings keep it honest.
  beast::get_lowest_layer(ws_).expires_never();
  beast::error_code ignored;  // a socket that refuses keeps the kernel's default: still bounded by the queue
  beast::get_lowest_layer(ws_).socket().set_option(
      boost::asio::socket_base::send_buffer_size(kWatchSendBufferBytes), ignored);
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(http::field::server, "physiod"); }));
  ws_.read_message_max(kWatchMaxClientMessage);
  ws_.text(true);
  ws_.async_accept(upgrade, beast::bind_front_handler(&WatchSession<Stream>::on_accept, this->shared_from_this()));
}

template <class Stream>
void WatchSession<Stream>::on_accept(beast::error_code ec) {
  if (ec) {
    options_.log(7, "watch: " + peer_ + ": handshake failed: " + ec.message());
    return;
  }
  guarded("joining", [&] {
    joined_ = true;
    for (SharedFrame& frame : hub_.join(this->shared_from_this())) queue(std::move(frame));
    read();
  });
}

template <class Stream>
void WatchSession<Stream>::read() {
  ws_.async_read(buffer_, beast::bind_front_handler(&WatchSession<Stream>::on_read, this->shared_from_this()));
}

template <class Stream>
void WatchSession<Stream>::on_read(beast::error_code ec, std::size_t) {
  if (ec) return;  // closed, reset, timed out or too long: the last handler's release ends the session
  guarded("reading", [&] {
    // A question about the connection (watch_commands.h), answered in the frames' order.
    WatchFrame reply = watch_reply(beast::buffers_to_string(buffer_.data()), ws_.got_text(), selection_);
    buffer_.consume(buffer_.size());
    queue(std::make_shared<const WatchFrame>(std::move(reply)));
    read();
  });
}

template <class Stream>
void WatchSession<Stream>::send(SharedFrame frame) {
  boost::asio::post(ws_.get_executor(),
                    beast::bind_front_handler(&WatchSession<Stream>::queue, this->shared_from_this(), std::move(frame)));
}

template <class Stream>
void WatchSession<Stream>::queue(SharedFrame frame) {
  if (!selection_.wants(frame->cls)) return;
  if (queue_.size() >= kWatchMaxQueued) {
    ++dropped_;
    hub_.count_dropped();
    return;
  }
  guarded("queueing a frame", [&] {
    queue_.push_back(std::move(frame));
    if (queue_.size() == 1) write_next();
  });
}

template <class Stream>
void WatchSession<Stream>::write_next() {
  // Re-arming cancels the last write's wait: the timer measures this write alone.
  stall_timer_.expires_after(options_.watch_stall_timeout);
  stall_timer_.async_wait(beast::bind_front_handler(&WatchSession<Stream>::on_stall, this->shared_from_this()));
  ws_.async_write(boost::asio::buffer(queue_.front()->text),
                  beast::bind_front_handler(&WatchSession<Stream>::on_write, this->shared_from_this()));
}

template <class Stream>
void WatchSession<Stream>::on_stall(beast::error_code ec) {
  if (ec) return;  // cancelled: the write completed, or the session closed
  options_.log(6, "watch: " + peer_ + ": nothing could be written to it for " +
                      std::to_string(options_.watch_stall_timeout.count()) + " ms (" + std::to_string(dropped_) +
                      " frames dropped); connection closed");
  close();
}

template <class Stream>
void WatchSession<Stream>::on_write(beast::error_code ec, std::size_t) {
  if (ec) {
    close();
    return;
  }
  queue_.pop_front();
  if (dropped_ > 0 && queue_.size() <= kWatchMaxQueued / 2) {
    // The client reads again: tell it what it lost, behind what it still has to read.
    nlohmann::ordered_json report{{"class", to_string(WatchClass::error)},
                                  {"message", "this client read too slowly: " + std::to_string(dropped_) +
                                                  " frames were dropped"},
                                  {"dropped", dropped_}};
    queue_.push_back(make_frame(WatchClass::error, json_text(report)));
    dropped_ = 0;
  }
  if (queue_.empty())
    stall_timer_.cancel();
  else
    guarded("writing", [&] { write_next(); });
}

template class WatchSession<PlainStream>;
template class WatchSession<TlsStream>;

}  // namespace physiod::api
