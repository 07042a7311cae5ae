// Listen address parsing.
#include "daemon/endpoint.h"

#include <charconv>

namespace physiod::daemon {

std::optional<boost::asio::ip::tcp::endpoint> parse_endpoint(const std::string& host_port) {
  const auto colon = host_port.rfind(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  std::string host = host_port.substr(0, colon);
  const std::string port_text = host_port.substr(colon + 1);
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc() || end != port_text.data() + port_text.size() || port > 65535 || port_text.empty())
    return std::nullopt;
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  if (host == "localhost") host = "127.0.0.1";
  boost::system::error_code err;
  const auto addr = boost::asio::ip::make_address(host, err);
  if (err) return std::nullopt;
  return boost::asio::ip::tcp::endpoint(addr, static_cast<unsigned short>(port));
}

std::string url_for(const boost::asio::ip::tcp::endpoint& ep) {
  const auto a = ep.address();
  std::string host = a.is_unspecified() ? (a.is_v6() ? "[::1]" : "127.0.0.1")
                     : a.is_v6()        ? "[" + a.to_string() + "]"
                                        : a.to_string();
  return "http://" + host + ":" + std::to_string(ep.port()) + "/";
}

}  // namespace physiod::daemon
