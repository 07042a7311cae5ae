// HTTPS and WSS test clients (see tls_client.h), on Boost.Beast 1.74's ssl_stream.
#include "tests/support/tls_client.h"

#include <openssl/ssl.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <stdexcept>

namespace physiod::test {
namespace beast = boost::beast;
namespace http = beast::http;
namespace ssl = boost::asio::ssl;
using tcp = boost::asio::ip::tcp;

namespace {

ssl::context client_context(const std::filesystem::path& trusted_pem, const std::string& host_name) {
  ssl::context context(ssl::context::tls_client);
  context.load_verify_file(trusted_pem.string());
  context.set_verify_mode(ssl::verify_peer);
  context.set_verify_callback(ssl::host_name_verification(host_name));
  return context;
}

// Connects to 127.0.0.1:port and completes a verified TLS handshake naming `host_name`.
void connect(beast::ssl_stream<beast::tcp_stream>& stream, boost::asio::io_context& ioc, int port,
             const std::string& host_name) {
  if (!SSL_set_tlsext_host_name(stream.native_handle(), host_name.c_str()))
    throw std::runtime_error("cannot set SNI");
  beast::get_lowest_layer(stream).expires_after(std::chrono::seconds(5));
  tcp::resolver resolver(ioc);
  beast::get_lowest_layer(stream).connect(resolver.resolve("127.0.0.1", std::to_string(port)));
  stream.handshake(ssl::stream_base::client);
}

}  // namespace

TlsReply https_get(int port, const std::string& target, const std::filesystem::path& trusted_pem,
                   const std::string& host_name) {
  TlsReply reply;
  try {
    boost::asio::io_context ioc;
    ssl::context context = client_context(trusted_pem, host_name);
    beast::ssl_stream<beast::tcp_stream> stream(ioc, context);
    connect(stream, ioc, port, host_name);
    http::request<http::empty_body> req(http::verb::get, target, 11);
    req.set(http::field::host, host_name);
    req.set(http::field::connection, "close");
    http::write(stream, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(stream, buffer, res);
    reply.status = res.result_int();
    reply.body = res.body();
    beast::error_code ignored;
    stream.shutdown(ignored);  // the server's close_notify; a short read here is no failure
  } catch (const std::exception& e) {
    reply.error = e.what();
  }
  return reply;
}

std::vector<nlohmann::json> wss_watch(int port, const std::filesystem::path& trusted_pem, const std::string& host_name,
                                      std::chrono::milliseconds duration) {
  boost::asio::io_context ioc;
  ssl::context context = client_context(trusted_pem, host_name);
  beast::websocket::stream<beast::ssl_stream<beast::tcp_stream>> ws(ioc, context);
  connect(ws.next_layer(), ioc, port, host_name);
  ws.handshake(host_name, "/api/v1/watch");
  std::vector<nlohmann::json> frames;
  const auto end = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < end) {
    beast::get_lowest_layer(ws).expires_after(std::chrono::seconds(3));
    beast::flat_buffer buffer;
    ws.read(buffer);
    frames.push_back(nlohmann::json::parse(beast::buffers_to_string(buffer.data()), nullptr, false));
  }
  ws.close(beast::websocket::close_code::normal);
  return frames;
}

}  // namespace physiod::test
