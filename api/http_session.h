// One HTTP connection: read a request, route it, write the response, repeat.
// Parse errors are answered (400, 413, 431) before the connection is closed. This is the
// boundary of one client's input: no exception leaves its handlers. One thrown while
// routing is answered 500 and the connection closed; each is logged with the peer and
// counted (ServerOptions::faults). Built for a plain and for a TLS connection (streams.h;
// explicit instantiations in http_session.cpp): on TLS, the handshake comes first and a
// close is TLS's close_notify. The routes run on ServerOptions::backend when it is set
// (the request handed over with a copy of the access policy, read here on the connection's
// thread, where the daemon replaces it on SIGHUP) and their answer comes back here to be
// written; so do a streamed download's pieces.
#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "api/http_types.h"
#include "api/router.h"
#include "api/server_options.h"
#include "api/streams.h"

namespace physiod::api {

// What the routes answered a request: a streamed download, a response, or the message
// of the exception they threw (answered 500).
struct Routed {
  std::optional<StreamedAnswer> streamed;
  std::optional<Response> response;
  std::string failure;
};
// A streamed download's next piece (none: the end), or the message of the exception
// its source threw (the connection is then closed: the head is gone already).
struct Piece {
  std::optional<std::string> text;
  std::optional<std::string> failure;
};

template <class Stream>
class HttpSession : public std::enable_shared_from_this<HttpSession<Stream>> {
 public:
  // `buffer`: what the connection_detector read already (the first bytes of a request or
  // of the TLS handshake).
  HttpSession(Stream stream, boost::beast::flat_buffer buffer, const RouteContext& ctx, const ServerOptions& options);
  void run();

 private:
  void on_handshake(boost::beast::error_code ec, std::size_t bytes);
  void read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void answer(Request req);
  // What the routes answered (on ServerOptions::backend), written on the connection's executor.
  void deliver(Routed routed, const Request& req);
  // A 401 (router.h's access_refusal) as one warning with the peer, rate-limited
  // (ServerOptions::refusal_log).
  void log_refusal(const Request& req, const Response& res);
  // Counts and logs an exception met while answering, and answers 500 if it still can.
  void internal_error(unsigned version, std::string_view what);
  void write(Response res);
  void on_write(bool close, boost::beast::error_code ec, std::size_t bytes);
  // A streamed download (router.h streamed_route): the head, then one chunk per piece of
  // its source, each asked for once the last is written (so a slow reader holds the
  // source, not the daemon's memory; one that takes nothing for idle_timeout is closed),
  // then the last chunk. An exception from the source after the head is logged, counted
  // and ends the connection without the last chunk (the client sees the body cut).
  void write_stream(StreamedAnswer answer);
  void on_stream_write(boost::beast::error_code ec, std::size_t bytes);
  void write_piece(Piece piece);
  void on_stream_end(boost::beast::error_code ec, std::size_t bytes);
  void close();

  Stream stream_;
  boost::beast::flat_buffer buffer_;
  const RouteContext& ctx_;
  const ServerOptions& options_;
  std::string peer_;  // "ADDRESS:PORT" of the client, for log lines
  Caller caller_;     // what the access rules know of the client
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<Response> pending_;
  std::unique_ptr<StreamedAnswer> streaming_;  // the download being written
  std::unique_ptr<http::response_serializer<http::empty_body>> stream_head_;
  std::string piece_;  // the chunk being written
  bool handed_over_ = false;  // stream_ moved into a WatchSession
};

extern template class HttpSession<PlainStream>;
extern template class HttpSession<TlsStream>;

}  // namespace physiod::api
