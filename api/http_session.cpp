// HTTP connection handling on Boost.Beast (1.74 API).
#include "api/http_session.h"

#include <boost/asio/dispatch.hpp>
#include <exception>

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

}  // namespace

HttpSession::HttpSession(boost::asio::ip::tcp::socket socket, const RouteContext& ctx, const ServerOptions& options)
    : stream_(std::move(socket)), ctx_(ctx), options_(options), peer_(peer_of(stream_.socket())) {}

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
      // The connection becomes a watch client; this session ends when on_read returns.
      std::make_shared<WatchSession>(beast::tcp_stream(stream_.release_socket()), *ctx_.watch, options_, peer_)
          ->run(std::move(req));
      return;
    }
    write(route(req, ctx_));
  } catch (const std::exception& e) {
    internal_error(version, e.what());
  } catch (...) {
    internal_error(version, "an exception that is not a std::exception");
  }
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
