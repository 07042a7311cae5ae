// HTTP connection handling on Boost.Beast (1.74 API).
#include "api/http_session.h"

#include <boost/asio/dispatch.hpp>
#include <exception>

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

}  // namespace

HttpSession::HttpSession(boost::asio::ip::tcp::socket socket, const RouteContext& ctx, const ServerOptions& options)
    : stream_(std::move(socket)),
      ctx_(ctx),
      options_(options),
      peer_(peer_of(stream_.socket())),
      caller_(caller_of(stream_.socket())) {}

void HttpSession::run() {
  boost::asio::dispatch(stream_.get_executor(), beast::bind_front_handler(&HttpSession::read, shared_from_this()));
}

void HttpSession::read() {
  parser_.emplace();
  parser_->body_limit(options_.body_limit_bytes);
  parser_->header_limit(options_.header_limit_bytes);
  stream_.expires_after(options_.idle_timeout);
  http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
}

void HttpSession::on_read(beast::error_code ec, std::size_t) {
  if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == boost::asio::error::operation_aborted ||
      ec == boost::asio::error::connection_reset || ec == boost::asio::error::eof) {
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

void HttpSession::answer(Request req) {
  const unsigned version = req.version();
  try {
    if (ctx_.watch && is_watch_upgrade(req)) {
      if (std::optional<Response> refused = access_refusal(req, ctx_, caller_)) {
        log_refusal(req, *refused);
        return write(std::move(*refused));
      }
      // The connection becomes a watch client; this session ends when on_read returns.
      std::make_shared<WatchSession>(beast::tcp_stream(stream_.release_socket()), *ctx_.watch, options_, peer_)
          ->run(std::move(req));
      return;
    }
    Response res = route(req, ctx_, caller_);
    if (res.result() == http::status::unauthorized) log_refusal(req, res);
    write(std::move(res));
  } catch (const std::exception& e) {
    internal_error(version, e.what());
  } catch (...) {
    internal_error(version, "an exception that is not a std::exception");
  }
}

void HttpSession::log_refusal(const Request& req, const Response& res) {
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

void HttpSession::internal_error(unsigned version, std::string_view what) {
  FaultCounters& faults = *options_.faults;
  faults.count(faults.http_internal_errors);
  options_.log(3, "http: " + peer_ + ": internal error, connection closed: " + std::string(what));
  if (stream_.socket().is_open())
    write(error_response(http::status::internal_server_error, "internal error", version, false));
}

void HttpSession::write(Response res) {
  res.set(http::field::server, "physiod");
  const bool close = !res.keep_alive();
  pending_ = std::make_shared<Response>(std::move(res));
  http::async_write(stream_, *pending_,
                    beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), close));
}

void HttpSession::on_write(bool close_after, beast::error_code ec, std::size_t) {
  pending_.reset();
  if (ec) return close();
  if (close_after) return close();
  read();
}

void HttpSession::close() {
  beast::error_code ec;
  stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send, ec);
}

}  // namespace physiod::api
