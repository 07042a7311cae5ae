// The server's TLS settings (tls.cert / tls.key): one OpenSSL context, shared by every
// HTTPS and WSS connection. A secure context is what browsers ask before they give a page
// the Screen Wake Lock and other features the dashboard uses; on a LAN gateway that means
// HTTPS with the gateway's own certificate (made at install, packaging/debian/postinst).
#pragma once

#include <boost/asio/ssl/context.hpp>
#include <filesystem>
#include <memory>

namespace physiod::api {

// A TLS server context with `certificate` (PEM, the leaf first, then any chain) and
// `private_key` (PEM, unencrypted), TLS 1.2 and later only. Throws std::runtime_error
// naming the file and OpenSSL's reason when a file is missing or unreadable, is not PEM,
// or the key does not match the certificate.
std::shared_ptr<boost::asio::ssl::context> make_tls_context(const std::filesystem::path& certificate,
                                                            const std::filesystem::path& private_key);

}  // namespace physiod::api
