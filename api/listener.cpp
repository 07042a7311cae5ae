// TCP accept loop.
#include "api/listener.h"

#include <boost/asio/strand.hpp>
#include <exception>
#include <string>

#include "api/http_session.h"

namespace physiod::api {

Listener::Listener(boost::asio::io_context& ioc, const boost::asio::ip::tcp::endpoint& endpoint,
                   const RouteContext& ctx, const ServerOptions& options)
    : ioc_(ioc), acceptor_(ioc), ctx_(ctx), options_(options) {
  acceptor_.open(endpoint.protocol());
  acceptor_.set_option(boost::asio::socket_base::reuse_address(true));
  acceptor_.bind(endpoint);
  acceptor_.listen(boost::asio::socket_base::max_listen_connections);
}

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
                               std::make_shared<HttpSession>(std::move(s), self->ctx_, self->options_)->run();
                             } catch (const std::exception& e) {
                               self->options_.faults->count(self->options_.faults->http_internal_errors);
                               self->options_.log(3, std::string("http: cannot start a connection: ") + e.what());
                             }
                           }
                           if (self->acceptor_.is_open()) self->accept();
                         });
}

}  // namespace physiod::api
