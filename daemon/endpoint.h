// "host:port" parsing for the listen address (IPv4, [IPv6], or "localhost").
#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <optional>
#include <string>

namespace physiod::daemon {

std::optional<boost::asio::ip::tcp::endpoint> parse_endpoint(const std::string& host_port);

// The URL a browser on this machine (or, for a wildcard address, the LAN) would use.
std::string url_for(const boost::asio::ip::tcp::endpoint& ep);

}  // namespace physiod::daemon
