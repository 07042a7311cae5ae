// Synchronous GET and POST over Boost.Beast.
#include "daemon/cli/http_client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace physiod::cli {
namespace beast = boost::beast;
namespace http = beast::http;

Url parse_url(const std::string& url) {
  constexpr std::string_view kScheme = "http://";
  if (!url.starts_with(kScheme)) throw std::invalid_argument("URL must start with http://: " + url);
  const std::string rest = url.substr(kScheme.size());
  const auto slash = rest.find('/');
  const std::string authority = rest.substr(0, slash);
  Url u;
  u.path = slash == std::string::npos ? "/" : rest.substr(slash);
  const auto colon = authority.rfind(':');
  const bool bracketed = !authority.empty() && authority.front() == '[';
  if (colon != std::string::npos && (!bracketed || authority[colon - 1] == ']')) {
    u.host = authority.substr(0, colon);
    u.port = authority.substr(colon + 1);
  } else {
    u.host = authority;
    u.port = "80";
  }
  if (bracketed && u.host.size() > 2) u.host = u.host.substr(1, u.host.size() - 2);
  if (u.host.empty() || u.port.empty()) throw std::invalid_argument("URL has no host or port: " + url);
  return u;
}

namespace {

// Connects and sends `req`; the stream is ready for the reply.
template <class Body>
void send_request(beast::tcp_stream& stream, const Url& url, http::request<Body>& req, const RequestOptions& options) {
  beast::error_code ec;
  boost::asio::ip::tcp::resolver resolver(stream.get_executor());
  const auto results = resolver.resolve(url.host, url.port, ec);
  if (ec) throw std::runtime_error("cannot resolve " + url.host + ": " + ec.message());
  stream.expires_after(std::chrono::seconds(options.timeout_s));
  stream.connect(results, ec);
  if (ec) throw std::runtime_error("cannot connect to " + url.host + ":" + url.port + ": " + ec.message());
  req.set(http::field::host, url.host);
  req.set(http::field::user_agent, "physio");
  if (!options.token.empty()) req.set(http::field::authorization, "Bearer " + options.token);
  http::write(stream, req, ec);
  if (ec) throw std::runtime_error("cannot send request: " + ec.message());
}

[[noreturn]] void no_reply(const Url& url, const beast::error_code& ec) {
  throw std::runtime_error("no valid reply from " + url.host + ":" + url.port + ": " + ec.message());
}

template <class Body>
HttpReply exchange(const Url& url, http::request<Body>& req, const RequestOptions& options) {
  boost::asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  send_request(stream, url, req, options);
  beast::error_code ec;
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res, ec);
  if (ec) no_reply(url, ec);
  stream.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
  return {res.result_int(), std::string(res[http::field::content_type]), std::move(res.body())};
}

}  // namespace

HttpReply http_get(const Url& url, const RequestOptions& options) {
  http::request<http::empty_body> req{http::verb::get, url.path, 11};
  return exchange(url, req, options);
}

HttpReply http_post(const Url& url, const std::string& json_body, const RequestOptions& options) {
  http::request<http::string_body> req{http::verb::post, url.path, 11};
  req.set(http::field::content_type, "application/json");
  req.body() = json_body;
  req.prepare_payload();
  return exchange(url, req, options);
}

HttpReply http_download(const Url& url, const RequestOptions& options,
                        const std::function<bool(std::string_view)>& sink) {
  boost::asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  http::request<http::empty_body> req{http::verb::get, url.path, 11};
  send_request(stream, url, req, options);
  beast::error_code ec;
  beast::flat_buffer buffer;
  http::response_parser<http::buffer_body> parser;
  // A session's raw IMU is hundreds of MB: no limit but the sink's. The largest value, not
  // boost::none: Boost 1.74's parser compares the Content-Length with the optional, and
  // any length is greater than none (basic_parser.ipp), so none refuses every body.
  parser.body_limit(std::numeric_limits<std::uint64_t>::max());
  http::read_header(stream, buffer, parser, ec);
  if (ec) no_reply(url, ec);
  HttpReply reply{parser.get().result_int(), std::string(parser.get()[http::field::content_type]), {}};
  std::array<char, kDownloadPieceBytes> piece{};
  while (!parser.is_done()) {
    parser.get().body().data = piece.data();
    parser.get().body().size = piece.size();
    http::read(stream, buffer, parser, ec);
    if (ec == http::error::need_buffer) ec = {};  // the piece is full: hand it on
    if (ec) no_reply(url, ec);
    const std::string_view got(piece.data(), piece.size() - parser.get().body().size);
    if (reply.status != 200)
      reply.body += got;  // the error's JSON body, small
    else if (!sink(got))
      throw std::runtime_error("download of " + url.path + " abandoned: the output failed");
  }
  stream.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
  return reply;
}

}  // namespace physiod::cli
