// Loopback test of a peer address (see peer.h).
#include "api/peer.h"

namespace physiod::api {

bool is_loopback_peer(const boost::asio::ip::address& address) {
  if (address.is_v6() && address.to_v6().is_v4_mapped())
    return boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, address.to_v6()).is_loopback();
  return address.is_loopback();
}

}  // namespace physiod::api
