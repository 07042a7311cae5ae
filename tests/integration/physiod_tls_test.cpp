// physiod's optional TLS (tls.cert, tls.key; api/tls_context.h): HTTPS and WSS beside
// plain HTTP on the same port, with the certificate the package makes at install
// (packaging/make-tls-certificate, the script postinst runs), checked by clients that
// verify the chain and the name as a browser does; and a certificate that does not load
// named in one error line while HTTP goes on.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/raw_http.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tls_client.h"
#include "tests/support/watch_client.h"

namespace {

using namespace std::chrono_literals;
using physiod::test::Process;
using physiod::test::RunResult;
using physiod::test::TempDir;
namespace fs = std::filesystem;

const std::string kMakeCertificate = std::string(PHYSIOD_SOURCE_DIR) + "/packaging/make-tls-certificate";

// The install's certificate for a gateway called `host`, in `dir`.
void make_certificate(const fs::path& dir, const std::string& host) {
  const RunResult r = physiod::test::run(
      {kMakeCertificate, (dir / "cert.pem").string(), (dir / "key.pem").string(), host});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(fs::status(dir / "key.pem").permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
}

fs::path write_config(const fs::path& dir, const std::string& cert, const std::string& key) {
  const fs::path path = dir / "physiod.json";
  std::ofstream(path) << nlohmann::json{{"tls", {{"cert", cert}, {"key", key}}}}.dump();
  return path;
}

class Daemon {
 public:
  Daemon(const fs::path& dir, const fs::path& config)
      : p_({PHYSIOD_BIN, "--config", config.string(), "--db", (dir / "s.db").string(), "--listen", "127.0.0.1:0",
            "--simulate"}) {
    url_ = physiod::test::daemon_url(p_);
  }
  ~Daemon() {
    p_.signal(SIGTERM);
    p_.wait(5s);
  }
  int port() const { return physiod::test::port_of(url_); }
  Process& process() { return p_; }

 private:
  Process p_;
  std::string url_;
};

TEST(PhysiodTls, ServesHttpsWssAndHttpOnOnePortWithTheInstallsCertificate) {
  TempDir dir;
  make_certificate(dir.path(), "gw-test");
  Daemon d(dir.path(), write_config(dir.path(), (dir / "cert.pem").string(), (dir / "key.pem").string()));
  ASSERT_GT(d.port(), 0) << d.process().output();
  const auto announced = d.process().wait_for_line("HTTPS and WSS at", 5s);
  ASSERT_TRUE(announced) << d.process().output();
  EXPECT_NE(announced->find("https://127.0.0.1:" + std::to_string(d.port()) + "/"), std::string::npos) << *announced;

  // Every name the certificate is made for verifies: the Avahi name and the host's own.
  for (const std::string name : {"physiod.local", "gw-test.local", "localhost"}) {
    const physiod::test::TlsReply r = physiod::test::https_get(d.port(), "/api/v1/health", dir / "cert.pem", name);
    ASSERT_TRUE(r.error.empty()) << name << ": " << r.error;
    EXPECT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(nlohmann::json::parse(r.body, nullptr, false).value("status", ""), "ok") << r.body;
  }
  // A name it is not made for fails verification: the client's check is real.
  EXPECT_FALSE(physiod::test::https_get(d.port(), "/api/v1/health", dir / "cert.pem", "other.example").error.empty());
  // Another gateway's certificate is not this one's: a client trusting only that one refuses.
  TempDir other;
  make_certificate(other.path(), "gw-other");
  EXPECT_FALSE(physiod::test::https_get(d.port(), "/api/v1/health", other / "cert.pem", "physiod.local").error.empty());

  // The same port still answers plain HTTP.
  const physiod::test::RawReply plain = physiod::test::raw_get(d.port(), "/api/v1/health");
  EXPECT_EQ(plain.status, 200) << plain.headers;

  // The watch over WSS: the version frame first, then live frames.
  const std::vector<nlohmann::json> frames = physiod::test::wss_watch(d.port(), dir / "cert.pem", "physiod.local", 1500ms);
  ASSERT_GE(frames.size(), 2u);
  EXPECT_EQ(frames.front().value("class", ""), "version") << frames.front().dump();
}

TEST(PhysiodTls, AMalformedHandshakeClosesThatConnectionOnly) {
  TempDir dir;
  make_certificate(dir.path(), "gw-test");
  Daemon d(dir.path(), write_config(dir.path(), (dir / "cert.pem").string(), (dir / "key.pem").string()));
  ASSERT_GT(d.port(), 0) << d.process().output();
  // A TLS record header (handshake, TLS 1.0) and a ClientHello's header, then bytes that
  // make no ClientHello: taken for TLS (connection_detector.h), refused by the handshake.
  const std::string junk = std::string("\x16\x03\x01\x00\x30\x01\x00\x00\x2c", 9) + std::string(44, '\xff');
  const physiod::test::RawReply r = physiod::test::raw_exchange(d.port(), junk, 3000ms);
  EXPECT_EQ(r.status, 0) << "a TLS stream is never answered in plain HTTP";
  const physiod::test::TlsReply ok = physiod::test::https_get(d.port(), "/api/v1/health", dir / "cert.pem", "physiod.local");
  EXPECT_TRUE(ok.error.empty()) << ok.error;
  EXPECT_EQ(ok.status, 200);
}

// A certificate that does not load is named in one error line; plain HTTP goes on (a
// gateway nobody logs into must still serve its coach) and HTTPS is refused.
TEST(PhysiodTls, ACertificateThatDoesNotLoadIsNamedAndHttpGoesOn) {
  TempDir dir;
  make_certificate(dir.path(), "gw-test");
  TempDir other;
  make_certificate(other.path(), "gw-other");
  std::ofstream(dir / "not-pem.txt") << "this is not a PEM file\n";
  const std::string cert = (dir / "cert.pem").string(), key = (dir / "key.pem").string();
  struct Case {
    std::string cert, key, message;
  };
  const Case cases[] = {
      {(dir / "missing.pem").string(), key, "certificate " + (dir / "missing.pem").string() + ": no such file"},
      {cert, (dir / "not-pem.txt").string(), "private key " + (dir / "not-pem.txt").string() + ": not a PEM private key"},
      {(dir / "not-pem.txt").string(), key, "certificate " + (dir / "not-pem.txt").string() + ": not a PEM certificate"},
      {cert, (other / "key.pem").string(), "does not match certificate " + cert},
      {cert, "", "tls.cert and tls.key are set together or not at all"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    TempDir run_dir;
    Daemon d(run_dir.path(), write_config(run_dir.path(), c.cert, c.key));
    ASSERT_GT(d.port(), 0) << d.process().output();
    EXPECT_NE(d.process().output().find(c.message), std::string::npos) << d.process().output();
    EXPECT_NE(d.process().output().find("serving plain HTTP only"), std::string::npos) << d.process().output();
    EXPECT_EQ(physiod::test::raw_get(d.port(), "/api/v1/health").status, 200);
    EXPECT_FALSE(physiod::test::https_get(d.port(), "/api/v1/health", dir / "cert.pem", "physiod.local").error.empty());
  }
}

}  // namespace
