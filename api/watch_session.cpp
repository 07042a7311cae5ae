// One WebSocket watch client (see watch_session.h), on Boost.Beast 1.74's websocket API.
#include "api/watch_session.h"

#include <boost/asio/post.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <exception>

#include "api/watch_commands.h"
#include "api/watch_hub.h"

namespace physiod::api {
namespace beast = boost::beast;
namespace websocket = beast::websocket;

template <class Stream>
WatchSession<Stream>::WatchSession(Stream stream, WatchHub& hub, const ServerOptions& options, std::string peer)
    : ws_(std::move(stream)), hub_(hub), options_(options), peer_(std::move(peer)) {}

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
    queue_.clear();
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }
}

template <class Stream>
void WatchSession<Stream>::run(Request upgrade) {
  // The HTTP idle timeout does not apply to a watch: websocket pings keep it honest.
  beast::get_lowest_layer(ws_).expires_never();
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
    for (std::shared_ptr<const std::string>& frame : hub_.join(this->shared_from_this())) queue(std::move(frame));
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
    std::string reply = watch_reply(beast::buffers_to_string(buffer_.data()), ws_.got_text());
    buffer_.consume(buffer_.size());
    queue(std::make_shared<const std::string>(std::move(reply)));
    read();
  });
}

template <class Stream>
void WatchSession<Stream>::send(std::shared_ptr<const std::string> frame) {
  boost::asio::post(ws_.get_executor(),
                    beast::bind_front_handler(&WatchSession<Stream>::queue, this->shared_from_this(), std::move(frame)));
}

template <class Stream>
void WatchSession<Stream>::queue(std::shared_ptr<const std::string> frame) {
  if (queue_.size() >= kWatchMaxQueued) {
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
  ws_.async_write(boost::asio::buffer(*queue_.front()),
                  beast::bind_front_handler(&WatchSession<Stream>::on_write, this->shared_from_this()));
}

template <class Stream>
void WatchSession<Stream>::on_write(beast::error_code ec, std::size_t) {
  if (ec) {
    queue_.clear();
    return;
  }
  queue_.pop_front();
  if (!queue_.empty()) guarded("writing", [&] { write_next(); });
}

template class WatchSession<PlainStream>;
template class WatchSession<TlsStream>;

}  // namespace physiod::api
