// The two kinds of connection physiod serves on one port: plain TCP, and TLS over TCP
// (when tls.cert/tls.key are set). A connection's first bytes say which
// (connection_detector.h); HttpSession and WatchSession are built for both.
#pragma once

#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/ssl/ssl_stream.hpp>

namespace physiod::api {

using PlainStream = boost::beast::tcp_stream;
using TlsStream = boost::beast::ssl_stream<boost::beast::tcp_stream>;

}  // namespace physiod::api
