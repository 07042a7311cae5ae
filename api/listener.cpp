// TCP accept loop.
#include "api/listener.h"

#include <sys/socket.h>

#include <boost/asio/strand.hpp>
#include <cerrno>
#include <exception>
#include <string>

#include "api/connection_detector.h"

namespace physiod::api {

boost::asio::ip::tcp::acceptor bind_acceptor(boost::asio::io_context& ioc, const boost::asio::ip::tcp::endpoint& endpoint) {
  boost::asio::ip::tcp::acceptor acceptor(ioc);
  acceptor.open(endpoint.protocol());
  acceptor.set_option(boost::asio::socket_base::reuse_address(true));
  acceptor.bind(endpoint);
  acceptor.listen(boost::asio::socket_base::max_listen_connections);
  return acceptor;
}

boost::asio::ip::tcp::acceptor adopt_acceptor(boost::asio::io_context& ioc, int fd) {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0)
    throw boost::system::system_error(errno, boost::system::system_category(), "getsockname");
  const auto protocol = address.ss_family == AF_INET6 ? boost::asio::ip::tcp::v6() : boost::asio::ip::tcp::v4();
  return boost::asio::ip::tcp::acceptor(ioc, protocol, fd);
}

Listener::Listener(boost::asio::io_context& ioc, boost::asio::ip::tcp::acceptor acceptor,
                   std::shared_ptr<boost::asio::ssl::context> tls, const RouteContext& ctx, const ServerOptions& options)
    : ioc_(ioc), acceptor_(std::move(acceptor)), tls_(std::move(tls)), ctx_(ctx), options_(options) {}

void Listener::start() { accept(); }

void Listener::stop() {
  boost::system::error_code ec;
  acceptor_.close(ec);
}

void Listener::accept() {
  acceptor_.async_accept(boost::asio::make_strand(ioc_),
                         [self = shared_from_this()](boost::system::error_code ec, boost::asio::ip::tcp::socket s) {
                           if (ec == boost::asio::error::operation_aborted) return;
                           if (ec) {
                             self->options_.log(4, "http: accept failed: " + ec.message());
                           } else {
                             // Whatever starting one connection throws, the next accept is armed.
                             try {
                               std::make_shared<ConnectionDetector>(std::move(s), self->tls_, self->ctx_, self->options_)->run();
                             } catch (const std::exception& e) {
                               self->options_.faults->count(self->options_.faults->http_internal_errors);
                               self->options_.log(3, std::string("http: cannot start a connection: ") + e.what());
                             }
                           }
                           if (self->acceptor_.is_open()) self->accept();
                         });
}

}  // namespace physiod::api
