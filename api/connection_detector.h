// The first step of every accepted connection: its first bytes say whether it is TLS (a
// ClientHello, RFC 8446 section 4.1.2) or plain HTTP, so that one port serves both
// (http://physiod.local/ and https://physiod.local/ reach the same physiod, as port 80
// and 443 of physiod.socket do). A TLS connection without a configured certificate is
// closed: there is nothing to answer it with.
#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <memory>

#include "api/router.h"
#include "api/server_options.h"
#include "api/streams.h"

namespace physiod::api {

class ConnectionDetector : public std::enable_shared_from_this<ConnectionDetector> {
 public:
  // `tls`: null when physiod serves plain HTTP only.
  ConnectionDetector(boost::asio::ip::tcp::socket socket, std::shared_ptr<boost::asio::ssl::context> tls,
                     const RouteContext& ctx, const ServerOptions& options);
  void run();

 private:
  void on_detect(boost::beast::error_code ec, bool is_tls);

  PlainStream stream_;
  std::shared_ptr<boost::asio::ssl::context> tls_;
  const RouteContext& ctx_;
  const ServerOptions& options_;
  boost::beast::flat_buffer buffer_;
};

}  // namespace physiod::api
