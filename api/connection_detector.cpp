// TLS or plain HTTP (see connection_detector.h), with Beast's detect_ssl.
#include "api/connection_detector.h"

#include <boost/asio/dispatch.hpp>
#include <boost/beast/core/detect_ssl.hpp>

#include "api/http_session.h"

namespace physiod::api {
namespace beast = boost::beast;

ConnectionDetector::ConnectionDetector(boost::asio::ip::tcp::socket socket, std::shared_ptr<boost::asio::ssl::context> tls,
                                       const RouteContext& ctx, const ServerOptions& options)
    : stream_(std::move(socket)), tls_(std::move(tls)), ctx_(ctx), options_(options) {}

void ConnectionDetector::run() {
  // A client that connects and says nothing is dropped after the HTTP idle timeout.
  stream_.expires_after(options_.idle_timeout);
  beast::async_detect_ssl(stream_, buffer_, beast::bind_front_handler(&ConnectionDetector::on_detect, shared_from_this()));
}

void ConnectionDetector::on_detect(beast::error_code ec, bool is_tls) {
  if (ec) return;  // closed or silent before its first bytes: nothing to answer
  if (!is_tls) {
    std::make_shared<HttpSession<PlainStream>>(std::move(stream_), std::move(buffer_), ctx_, options_)->run();
    return;
  }
  if (!tls_) {
    options_.faults->count(options_.faults->http_malformed);
    options_.log(7, "https: a TLS connection, but no certificate is configured (tls.cert, tls.key); closed");
    beast::error_code ignored;
    stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ignored);
    return;
  }
  std::make_shared<HttpSession<TlsStream>>(TlsStream(std::move(stream_), *tls_), std::move(buffer_), ctx_, options_)
      ->run();
}

}  // namespace physiod::api
