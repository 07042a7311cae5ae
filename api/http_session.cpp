// HTTP connection handling on Boost.Beast (1.74 API).
#include "api/http_session.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/ssl/error.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <exception>
#include <type_traits>

#include "api/peer.h"
#include "api/target.h"
#include "api/watch_session.h"

namespace physiod::api {
namespace beast = boost::beast;

namespace {

std::string peer_of(const boost::asio::ip::tcp::socket& s) {
  boost::system::error_code ec;
  const auto ep = s.remote_endpoint(ec);
  if (ec) return "unknown peer";
  return ep.address().to_string() + ":" + std::to_string(ep.port());
}

Caller caller_of(const boost::asio::ip::tcp::socket& s) {
  boost::system::error_code ec;
  const auto ep = s.remote_endpoint(ec);
  return Caller{!ec && is_loopback_peer(ep.address())};
}

// How long a TLS close_notify exchange may take before the socket is simply closed.
constexpr std::chrono::seconds kTlsShutdownTimeout{5};

Routed routed(const Request& req, const RouteContext& ctx, const Caller& caller) {
  try {
    if (std::optional<StreamedAnswer> streamed = streamed_route(req, ctx, caller)) return {std::move(streamed), {}, {}};
    return {{}, route(req, ctx, caller), {}};
  } catch (const std::exception& e) {
    return {{}, {}, e.what()};
  } catch (...) {
    return {{}, {}, "an exception that is not a std::exception"};
  }
}

Piece next_piece(StreamedAnswer& answer) {
  try {
    // An empty piece would be the last chunk (RFC 9112 section 7.1): skipped.
    std::optional<std::string> piece;
    do piece = answer.next();
    while (piece && piece->empty());
    return {std::move(piece), {}};
  } catch (const std::exception& e) {
    return {{}, e.what()};
  } catch (...) {
    return {{}, "an exception that is not a std::exception"};
  }
}

// A request handed to the backend's executor, with what routing it reads.
struct BackendJob {
  Request req;
  AccessPolicy access;  // a copy, made on the connection's thread
  Routed routed;
};

}  // namespace

template <class Stream>
HttpSession<Stream>::HttpSession(Stream stream, beast::flat_buffer buffer, const RouteContext& ctx,
                                 const ServerOptions& options)
    : stream_(std::move(stream)),
      buffer_(std::move(buffer)),
      ctx_(ctx),
      options_(options),
      peer_(peer_of(beast::get_lowest_layer(stream_).socket())),
      caller_(caller_of(beast::get_lowest_layer(stream_).socket())) {}

template <class Stream>
void HttpSession<Stream>::run() {
  if constexpr (std::is_same_v<Stream, TlsStream>) {
    beast::get_lowest_layer(stream_).expires_after(options_.idle_timeout);
    // The detector's bytes are the start of the ClientHello.
    stream_.async_handshake(boost::asio::ssl::stream_base::server, buffer_.data(),
                            beast::bind_front_handler(&HttpSession::on_handshake, this->shared_from_this()));
  } else {
    boost::asio::dispatch(stream_.get_executor(), beast::bind_front_handler(&HttpSession::read, this->shared_from_this()));
  }
}

template <class Stream>
void HttpSession<Stream>::on_handshake(beast::error_code ec, std::size_t used) {
  if (ec) {
    options_.faults->count(options_.faults->http_malformed);
    options_.log(7, "https: " + peer_ + ": TLS handshake failed: " + ec.message());
    return;
  }
  buffer_.consume(used);
  read();
}

template <class Stream>
void HttpSession<Stream>::read() {
  parser_.emplace();
  parser_->body_limit(options_.body_limit_bytes);
  parser_->header_limit(options_.header_limit_bytes);
  beast::get_lowest_layer(stream_).expires_after(options_.idle_timeout);
  http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::on_read, this->shared_from_this()));
}

template <class Stream>
void HttpSession<Stream>::on_read(beast::error_code ec, std::size_t) {
  if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == boost::asio::error::operation_aborted ||
      ec == boost::asio::error::connection_reset || ec == boost::asio::error::eof ||
      ec == boost::asio::ssl::error::stream_truncated) {
    return close();
  }
  FaultCounters& faults = *options_.faults;
  if (ec == http::error::body_limit) {
    faults.count(faults.http_malformed);
    return write(error_response(http::status::payload_too_large,
                                "request body exceeds " + std::to_string(options_.body_limit_bytes) + " bytes", 11,
                                false));
  }
  if (ec == http::error::header_limit) {
    faults.count(faults.http_malformed);
    return write(error_response(http::status::request_header_fields_too_large, "request headers too large", 11, false));
  }
  if (ec) {
    faults.count(faults.http_malformed);
    options_.log(7, "http: " + peer_ + ": malformed request: " + ec.message());
    return write(error_response(http::status::bad_request, "malformed request: " + ec.message(), 11, false));
  }
  faults.count(faults.http_requests);
  answer(parser_->release());
}

template <class Stream>
void HttpSession<Stream>::answer(Request req) {
  const unsigned version = req.version();
  try {
    if (ctx_.watch && is_watch_upgrade(req)) {
      if (std::optional<Response> refused = access_refusal(req, ctx_, caller_)) {
        log_refusal(req, *refused);
        return write(std::move(*refused));
      }
      // The connection becomes a watch client; this session ends when on_read returns,
      // and touches the moved-from stream no more (internal_error).
      handed_over_ = true;
      std::make_shared<WatchSession<Stream>>(std::move(stream_), *ctx_.watch, options_, peer_)->run(std::move(req));
      return;
    }
    if (!options_.backend) return deliver(routed(req, ctx_, caller_), req);
    auto job = std::make_shared<BackendJob>(BackendJob{std::move(req), ctx_.access ? *ctx_.access : AccessPolicy{}, {}});
    const boost::asio::any_io_executor& executor =
        options_.refit && is_refit_request(job->req) ? options_.refit : options_.backend;
    boost::asio::post(executor, [self = this->shared_from_this(), job, home = stream_.get_executor()] {
      RouteContext ctx = self->ctx_;
      ctx.access = &job->access;
      job->routed = routed(job->req, ctx, self->caller_);
      boost::asio::post(home, [self, job] { self->deliver(std::move(job->routed), job->req); });
    });
  } catch (const std::exception& e) {
    internal_error(version, e.what());
  } catch (...) {
    internal_error(version, "an exception that is not a std::exception");
  }
}

template <class Stream>
void HttpSession<Stream>::deliver(Routed routed, const Request& req) {
  if (routed.streamed) return write_stream(std::move(*routed.streamed));
  if (!routed.response) return internal_error(req.version(), routed.failure);
  if (routed.response->result() == http::status::unauthorized) log_refusal(req, *routed.response);
  write(std::move(*routed.response));
}

template <class Stream>
void HttpSession<Stream>::log_refusal(const Request& req, const Response& res) {
  const std::optional<std::uint64_t> held_back = options_.refusal_log->admit(RateLimitedLog::Clock::now());
  if (!held_back) return;
  // The path only: a query may hold a token (a wrong one is someone's guess or a stale
  // one, a right one refused on a write still a secret), and a token is never logged.
  const auto target = parse_target(req.target());
  const std::string path = target ? target->path : std::string("(malformed target)");
  const bool wrong = res[http::field::www_authenticate].find("invalid_token") != std::string_view::npos;
  options_.log(4, "http: " + peer_ + ": refused " + std::string(req.method_string()) + " " + path + ": " +
                      (wrong ? "wrong token" : "no token") +
                      (*held_back > 0 ? " (" + std::to_string(*held_back) + " more refused since the last such line)"
                                      : std::string()));
}

template <class Stream>
void HttpSession<Stream>::internal_error(unsigned version, std::string_view what) {
  FaultCounters& faults = *options_.faults;
  faults.count(faults.http_internal_errors);
  options_.log(3, "http: " + peer_ + ": internal error, connection closed: " + std::string(what));
  if (handed_over_) return;  // the watch session owns the connection (and closes it)
  if (beast::get_lowest_layer(stream_).socket().is_open())
    write(error_response(http::status::internal_server_error, "internal error", version, false));
}

template <class Stream>
void HttpSession<Stream>::write(Response res) {
  res.set(http::field::server, "physiod");
  const bool close = !res.keep_alive();
  pending_ = std::make_shared<Response>(std::move(res));
  http::async_write(stream_, *pending_,
                    beast::bind_front_handler(&HttpSession::on_write, this->shared_from_this(), close));
}

template <class Stream>
void HttpSession<Stream>::on_write(bool close_after, beast::error_code ec, std::size_t) {
  pending_.reset();
  if (ec) return close();
  if (close_after) return close();
  read();
}

template <class Stream>
void HttpSession<Stream>::write_stream(StreamedAnswer answer) {
  answer.head.set(http::field::server, "physiod");
  streaming_ = std::make_unique<StreamedAnswer>(std::move(answer));
  stream_head_ = std::make_unique<http::response_serializer<http::empty_body>>(streaming_->head);
  beast::get_lowest_layer(stream_).expires_after(options_.idle_timeout);
  http::async_write_header(stream_, *stream_head_,
                           beast::bind_front_handler(&HttpSession::on_stream_write, this->shared_from_this()));
}

template <class Stream>
void HttpSession<Stream>::on_stream_write(beast::error_code ec, std::size_t) {
  if (ec) return close();  // the client went away or took nothing for idle_timeout
  if (!options_.backend) return write_piece(next_piece(*streaming_));
  // The connection does nothing with streaming_ until the piece comes back.
  boost::asio::post(options_.backend, [self = this->shared_from_this(), home = stream_.get_executor()] {
    boost::asio::post(home, [self, piece = next_piece(*self->streaming_)]() mutable { self->write_piece(std::move(piece)); });
  });
}

template <class Stream>
void HttpSession<Stream>::write_piece(Piece next) {
  if (next.failure) {
    FaultCounters& faults = *options_.faults;
    faults.count(faults.http_internal_errors);
    options_.log(3, "http: " + peer_ + ": a streamed download failed, connection closed: " + *next.failure);
    return close();
  }
  std::optional<std::string>& piece = next.text;
  beast::get_lowest_layer(stream_).expires_after(options_.idle_timeout);
  if (!piece) {
    boost::asio::async_write(stream_, http::make_chunk_last(),
                             beast::bind_front_handler(&HttpSession::on_stream_end, this->shared_from_this()));
    return;
  }
  piece_ = std::move(*piece);
  boost::asio::async_write(stream_, http::make_chunk(boost::asio::buffer(piece_)),
                           beast::bind_front_handler(&HttpSession::on_stream_write, this->shared_from_this()));
}

template <class Stream>
void HttpSession<Stream>::on_stream_end(beast::error_code ec, std::size_t) {
  const bool keep_alive = streaming_->head.keep_alive();
  stream_head_.reset();
  streaming_.reset();
  piece_.clear();
  piece_.shrink_to_fit();
  if (ec || !keep_alive) return close();
  read();
}

template <class Stream>
void HttpSession<Stream>::close() {
  if constexpr (std::is_same_v<Stream, TlsStream>) {
    beast::get_lowest_layer(stream_).expires_after(kTlsShutdownTimeout);
    stream_.async_shutdown([self = this->shared_from_this()](beast::error_code) {});
  } else {
    beast::error_code ec;
    stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send, ec);
  }
}

template class HttpSession<PlainStream>;
template class HttpSession<TlsStream>;

}  // namespace physiod::api
