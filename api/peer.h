// What the access rules need to know of a connection's peer.
#pragma once

#include <boost/asio/ip/address.hpp>

namespace physiod::api {

// True for 127.0.0.0/8, ::1, and an IPv4-mapped loopback address (::ffff:127.x.y.z, what a
// dual-stack socket bound to "::" sees of an IPv4 loopback client; RFC 4291 section
// 2.5.5.2).
bool is_loopback_peer(const boost::asio::ip::address& address);

}  // namespace physiod::api
