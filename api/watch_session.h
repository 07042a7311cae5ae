// One WebSocket watch client (see watch_hub.h): the handshake on the upgraded HTTP
// connection, then the frames the hub hands it of the classes the client takes
// (watch_selection.h), written one at a time in order. Its queue is bounded
// (kWatchMaxQueued frames, about 10 s of the daemon's frames): a client that reads too
// slowly loses the newest frames rather than growing the daemon's memory. They are
// counted (here and in the hub), and once its queue has drained to half an "error" frame
// tells the client how many it lost. A client none of whose frames could be written for
// ServerOptions::watch_stall_timeout is closed. What the client sends (at most
// kWatchMaxClientMessage bytes a message) is answered on the connection by watch_reply()
// (watch_commands.h: a ping's pong, a watch's settings, an error frame for anything
// else, the connection kept); its close ends the session. No exception leaves its handlers: one is logged with the
// peer, counted (ServerOptions::faults) and ends the session. Built for a plain and for a
// TLS connection (streams.h; explicit instantiations in watch_session.cpp).
#pragma once

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "api/http_types.h"
#include "api/server_options.h"
#include "api/streams.h"
#include "api/watch_selection.h"
#include "api/watch_subscriber.h"

namespace physiod::api {

class WatchHub;

inline constexpr std::size_t kWatchMaxQueued = 1024;
inline constexpr std::size_t kWatchMaxClientMessage = 64 << 10;  // bytes; Beast's default is 16 MiB
// The kernel's send buffer of a watch connection (SO_SNDBUF, which Linux doubles for its
// bookkeeping, socket(7)): fixed, because Linux's autotuning grows it to several MB on a
// fast link (tcp_wmem's maximum, 4 MB by default) whether or not the client reads, which
// would hide a client that stopped reading from the stall timeout for minutes (at the
// watch's few kB/s) and cost MBs of kernel memory per client. 64 KB is many seconds of
// frames (an imu frame is about 300 bytes at 10 Hz, a model frame a few kB).
inline constexpr int kWatchSendBufferBytes = 64 << 10;

template <class Stream>
class WatchSession final : public WatchSubscriber, public std::enable_shared_from_this<WatchSession<Stream>> {
 public:
  // `peer`: "ADDRESS:PORT" of the client, for log lines.
  WatchSession(Stream stream, WatchHub& hub, const ServerOptions& options, std::string peer);
  ~WatchSession() override;

  // Completes the handshake for `upgrade` (the HTTP request that asked for it).
  void run(Request upgrade);
  // Thread-safe: queues `frame` on the session's executor.
  void send(SharedFrame frame) override;

 private:
  void on_accept(boost::beast::error_code ec);
  void read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void queue(SharedFrame frame);
  void write_next();
  void on_write(boost::beast::error_code ec, std::size_t bytes);
  void on_stall(boost::beast::error_code ec);
  void close();
  // Runs `step`; an exception from it is logged, counted and ends the session.
  template <class Step>
  void guarded(const char* what, Step&& step);

  boost::beast::websocket::stream<Stream> ws_;
  boost::beast::flat_buffer buffer_;
  WatchHub& hub_;
  const ServerOptions& options_;
  const std::string peer_;
  // The executor's only, as what follows.
  std::deque<SharedFrame> queue_;
  WatchSelection selection_;
  boost::asio::steady_timer stall_timer_;  // runs while a write is outstanding
  std::uint64_t dropped_ = 0;              // frames lost since the client was last told
  bool joined_ = false;
};

extern template class WatchSession<PlainStream>;
extern template class WatchSession<TlsStream>;

}  // namespace physiod::api
