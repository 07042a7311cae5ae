// HTTPS and WSS clients of a running physiod, for integration tests: OpenSSL through
// Boost.Asio, verifying the server's certificate against a given file and host name as a
// browser does (so a test passes only when the chain, the name and the key all hold).
#pragma once

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace physiod::test {

struct TlsReply {
  std::string error;  // non-empty: the connection, the handshake or the verification failed
  int status = 0;
  std::string body;
};

// GET `target` from 127.0.0.1:`port` over TLS, trusting `trusted_pem` only and checking
// that the certificate names `host_name` (sent as SNI too).
TlsReply https_get(int port, const std::string& target, const std::filesystem::path& trusted_pem,
                   const std::string& host_name);

// The watch over WSS (same checks): the frames read for `duration`; throws on failure.
std::vector<nlohmann::json> wss_watch(int port, const std::filesystem::path& trusted_pem, const std::string& host_name,
                                      std::chrono::milliseconds duration);

}  // namespace physiod::test
