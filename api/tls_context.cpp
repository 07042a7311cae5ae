// The server's OpenSSL context (see tls_context.h), on Boost.Asio's ssl::context.
#include "api/tls_context.h"

#include <boost/asio/ssl/error.hpp>

#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>

#include <cerrno>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <system_error>

namespace physiod::api {
namespace ssl = boost::asio::ssl;
namespace fs = std::filesystem;

namespace {

// OpenSSL's own reason for `ec` (e.g. "no start line" for a file that is not PEM).
std::string reason(const boost::system::error_code& ec) {
  const std::string m = ec.message();
  return m.empty() ? "error " + std::to_string(ec.value()) : m;
}

// Reading the file first gives the plain "No such file or directory" or "Permission
// denied" that OpenSSL's PEM reader reports only as a system library error.
void check_readable(const fs::path& file, const char* what) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw std::runtime_error(std::string(what) + " " + file.string() + ": no such file");
  if (fs::is_directory(file, ec)) throw std::runtime_error(std::string(what) + " " + file.string() + ": is a folder");
  if (FILE* f = std::fopen(file.c_str(), "rb")) {
    std::fclose(f);
  } else {
    throw std::runtime_error(std::string(what) + " " + file.string() + ": " + std::generic_category().message(errno));
  }
}

}  // namespace

std::shared_ptr<ssl::context> make_tls_context(const fs::path& certificate, const fs::path& private_key) {
  check_readable(certificate, "certificate");
  check_readable(private_key, "private key");
  auto context = std::make_shared<ssl::context>(ssl::context::tls_server);
  // TLS 1.0 and 1.1 are deprecated (RFC 8996); every browser that has Wake Lock speaks 1.2.
  SSL_CTX_set_min_proto_version(context->native_handle(), TLS1_2_VERSION);
  context->set_options(ssl::context::default_workarounds | ssl::context::no_compression |
                       ssl::context::single_dh_use);
  boost::system::error_code ec;
  context->use_certificate_chain_file(certificate.string(), ec);
  if (ec) throw std::runtime_error("certificate " + certificate.string() + ": not a PEM certificate (" + reason(ec) + ")");
  context->use_private_key_file(private_key.string(), ssl::context::pem, ec);
  // OpenSSL compares a key with the certificate as it loads it (SSL_CTX_use_PrivateKey).
  if (ec && ec.category() == boost::asio::error::get_ssl_category() &&
      ERR_GET_REASON(static_cast<unsigned long>(ec.value())) == X509_R_KEY_VALUES_MISMATCH)
    throw std::runtime_error("private key " + private_key.string() + " does not match certificate " + certificate.string());
  if (ec) throw std::runtime_error("private key " + private_key.string() + ": not a PEM private key (" + reason(ec) + ")");
  if (SSL_CTX_check_private_key(context->native_handle()) != 1) {
    ERR_clear_error();
    throw std::runtime_error("private key " + private_key.string() + " does not match certificate " + certificate.string());
  }
  return context;
}

}  // namespace physiod::api
