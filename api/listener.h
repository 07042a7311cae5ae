// Accepts TCP connections and hands each to a ConnectionDetector (plain HTTP or TLS).
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/context.hpp>
#include <memory>

#include "api/router.h"
#include "api/server_options.h"

namespace physiod::api {

// A listening acceptor bound to `endpoint`; throws boost::system::system_error (e.g.
// address in use, or a port below 1024 without CAP_NET_BIND_SERVICE).
boost::asio::ip::tcp::acceptor bind_acceptor(boost::asio::io_context& ioc, const boost::asio::ip::tcp::endpoint& endpoint);
// A listening socket someone else bound (systemd's socket activation) as an acceptor; the
// acceptor owns `fd` from now on. Throws boost::system::system_error.
boost::asio::ip::tcp::acceptor adopt_acceptor(boost::asio::io_context& ioc, int fd);

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // `acceptor` listens already (bind_acceptor or adopt_acceptor). `tls`: the context of
  // HTTPS and WSS connections (tls_context.h); null: plain HTTP only.
  Listener(boost::asio::io_context& ioc, boost::asio::ip::tcp::acceptor acceptor,
           std::shared_ptr<boost::asio::ssl::context> tls, const RouteContext& ctx, const ServerOptions& options);
  void start();
  void stop();
  boost::asio::ip::tcp::endpoint local_endpoint() const { return acceptor_.local_endpoint(); }

 private:
  void accept();

  boost::asio::io_context& ioc_;
  boost::asio::ip::tcp::acceptor acceptor_;
  std::shared_ptr<boost::asio::ssl::context> tls_;
  const RouteContext& ctx_;
  const ServerOptions& options_;
};

}  // namespace physiod::api
