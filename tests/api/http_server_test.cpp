// The server's boundary (issue 13): a real Listener on a loopback port, on its own
// io_context thread. An exception thrown while routing is answered 500, logged with the
// peer and counted, and the server keeps serving; malformed requests are answered 400
// and counted; garbage after a watch upgrade closes that connection only.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tests/api/loopback_server.h"
#include "tests/support/raw_http.h"
#include "tests/support/temp_dir.h"

namespace physiod::api {
namespace {

// Health throws, as a bug met by an odd input would.
class ThrowingBackend final : public Backend {
 public:
  HealthReport health() const override { throw std::runtime_error("backend bug"); }
  SessionReply start_session(const SessionStart&) override { throw std::runtime_error("backend bug"); }
  SessionReply stop_session(std::int64_t) override { throw std::runtime_error("backend bug"); }
  SessionReply session(std::int64_t) const override { throw std::runtime_error("backend bug"); }
  SessionPage sessions(const SessionQuery&) const override { throw std::runtime_error("backend bug"); }
  SessionReply delete_session(std::int64_t) override { throw std::runtime_error("backend bug"); }
  MarkerReply add_marker(std::int64_t, const MarkerRequest&) override { throw std::runtime_error("backend bug"); }
  ExportReply export_session(std::int64_t, SessionExport) const override { throw std::runtime_error("backend bug"); }
  StreamedExport export_imu(std::int64_t, ImuFormat) const override { throw std::runtime_error("backend bug"); }
  std::vector<AthleteView> athletes() const override { throw std::runtime_error("backend bug"); }
  AthleteReply create_athlete(const AthleteFields&) override { throw std::runtime_error("backend bug"); }
  AthleteReply athlete(std::int64_t) const override { throw std::runtime_error("backend bug"); }
  AthleteReply update_athlete(std::int64_t, const AthleteFields&) override { throw std::runtime_error("backend bug"); }
  AthleteReply delete_athlete(std::int64_t, bool) override { throw std::runtime_error("backend bug"); }
  ExportReply export_athlete(std::int64_t) const override { throw std::runtime_error("backend bug"); }
  ProcedureReply start_calibration(const ProcedureRequest&) override { throw std::runtime_error("backend bug"); }
  ProcedureReply calibration_procedure() const override { throw std::runtime_error("backend bug"); }
  ProcedureReply command_calibration(ProcedureCommand, std::optional<int>) override { throw std::runtime_error("backend bug"); }
  std::vector<CalibrationView> calibrations() const override { throw std::runtime_error("backend bug"); }
  CalibrationReply calibration(std::int64_t) const override { throw std::runtime_error("backend bug"); }
  CalibrationReply activate_calibration(std::int64_t) override { throw std::runtime_error("backend bug"); }
  CalibrationReply import_calibration(const std::string&) override { throw std::runtime_error("backend bug"); }
  SimulationReply hold_simulated_imu(const std::optional<SimulatedPose>&) override { throw std::runtime_error("backend bug"); }
  ExportReply refit_model(std::int64_t, const RefitRequest&) const override { throw std::runtime_error("backend bug"); }
};

class Server {
 public:
  explicit Server(const std::filesystem::path& web) : server_(backend_, web, ServerOptions{}, false) {}
  int port() const { return server_.port(); }
  FaultReport faults() const { return snapshot(*server_.options().faults); }
  std::vector<std::string> lines() { return server_.lines(); }

 private:
  ThrowingBackend backend_;
  test_support::LoopbackServer server_;
};

TEST(HttpServer, AnExceptionWhileRoutingIs500AndTheServerServesOn) {
  test::TempDir dir;
  std::filesystem::create_directories(dir / "web");
  test::write_file(dir / "web" / "index.html", "<h1>home</h1>");
  Server s(dir / "web");

  const test::RawReply bad = test::raw_get(s.port(), "/api/v1/health");
  EXPECT_EQ(bad.status, 500) << bad.headers;
  EXPECT_EQ(nlohmann::json::parse(bad.body)["error"]["message"], "internal error") << "no internals to the client";
  EXPECT_NE(bad.headers.find("Connection: close"), std::string::npos) << bad.headers;

  const test::RawReply good = test::raw_get(s.port(), "/index.html");
  EXPECT_EQ(good.status, 200);
  EXPECT_EQ(good.body, "<h1>home</h1>");

  const FaultReport f = s.faults();
  EXPECT_EQ(f.http_requests, 2u);
  EXPECT_EQ(f.http_internal_errors, 1u);
  bool logged = false;
  for (const std::string& l : s.lines())
    logged |= l.starts_with("<3>http: 127.0.0.1:") && l.find("internal error") != std::string::npos &&
              l.find("backend bug") != std::string::npos;
  EXPECT_TRUE(logged) << "one error line naming the peer and the exception";
}

TEST(HttpServer, MalformedRequestsAre400AndCounted) {
  test::TempDir dir;
  Server s(dir / "web");
  for (const std::string& req : {std::string("GARBAGE\r\n\r\n"), std::string("GET / HTTP/1.1\r\nHost x\r\n\r\n"),
                                std::string("GET / HTTP/1.1\r\nContent-Length: -1\r\n\r\n"),
                                std::string("POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n")}) {
    const test::RawReply r = test::raw_exchange(s.port(), req);
    EXPECT_EQ(r.status, 400) << req;
    EXPECT_TRUE(nlohmann::json::parse(r.body).contains("error")) << req;
  }
  EXPECT_EQ(s.faults().http_malformed, 4u);
}

TEST(HttpServer, GarbageAfterAWatchUpgradeClosesThatConnectionOnly) {
  test::TempDir dir;
  std::filesystem::create_directories(dir / "web");
  test::write_file(dir / "web" / "index.html", "ok");
  Server s(dir / "web");
  const std::string upgrade =
      "GET /api/v1/watch HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
  // An unmasked frame (clients must mask, RFC 6455 section 5.1), then bytes of no frame.
  const test::RawReply r = test::raw_exchange(s.port(), upgrade + "\x81\x05hello\xff\xff\xff\xff", std::chrono::milliseconds(2000));
  EXPECT_EQ(r.status, 101) << r.headers;
  EXPECT_EQ(test::raw_get(s.port(), "/index.html").status, 200);
  EXPECT_EQ(s.faults().watch_errors, 0u) << "a protocol error is the client's, not an exception";
}

}  // namespace
}  // namespace physiod::api
