// physio as a client of the REST API (issue 15): `physio sessions`, `physio athletes` and
// `physio export` against the real physiod --simulate with a short stored session. Each
// export's file is byte for byte what the route serves (read here with a raw HTTP
// request; the IMU's chunked body decoded), a refused export (no such session, a wrong
// token) exits 1 with the daemon's reason and leaves the file it would have replaced as it
// was, with no temporary file beside it, and bad usage exits 2.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/raw_http.h"
#include "tests/support/temp_dir.h"
#include "tests/support/watch_client.h"  // port_of

namespace physiod::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using json = nlohmann::json;

std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(PhysioClient, SessionsAthletesAndEveryExportAreWhatTheRoutesServe) {
  TempDir dir;
  const fs::path db = dir / "s.db";
  Process daemon({PHYSIOD_BIN, "--simulate", "--speed", "10", "--db", db.string(), "--listen", "127.0.0.1:0"});
  std::string url = daemon_url(daemon);
  ASSERT_FALSE(url.empty()) << daemon.output();
  url.pop_back();
  const auto streaming = [](const json& d) { return d.is_object() && d["state"] == "streaming"; };
  ASSERT_TRUE(streaming(wait_for_device(url, "imu", 20s, streaming))) << daemon.output();
  ASSERT_TRUE(streaming(wait_for_device(url, "gas", 20s, streaming))) << daemon.output();
  const std::vector<std::string> at{"--url", url, "--db", db.string()};
  const auto physio = [&](std::vector<std::string> argv) {
    argv.insert(argv.begin(), PHYSIO_BIN);
    argv.insert(argv.end(), at.begin(), at.end());
    return run(argv);
  };

  // A 40-s session (4 s of wall time) with its breaths, events and raw IMU stored.
  RunResult r = physio({"session", "start", "--name", "Ann", "--age", "30", "--mass-kg", "62"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::this_thread::sleep_for(4s);
  ASSERT_EQ(physio({"session", "stop", "1"}).exit_code, 0);
  ASSERT_EQ(wait_for_session(url, db, 1, 30s, [](const json& j) { return j["state"] == "stopped"; })["state"], "stopped");

  r = physio({"sessions"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json page = json::parse(r.out);
  ASSERT_EQ(page["sessions"].size(), 1u);
  EXPECT_EQ(page["sessions"][0]["id"], 1);
  EXPECT_EQ(page["sessions"][0]["state"], "stopped");
  r = physio({"athletes"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json athletes = json::parse(r.out);
  ASSERT_EQ(athletes["athletes"].size(), 1u) << r.out;
  EXPECT_EQ(athletes["athletes"][0]["name"], "Ann");
  r = physio({"athletes", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["mass_kg"], 62.0);
  r = physio({"athletes", "7"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("physio athletes: the daemon answered 404: "), std::string::npos) << r.err;

  std::string token;
  std::getline(std::ifstream(dir / "token"), token);
  const int port = port_of(url + "/");
  const auto served = [&](const std::string& target) {
    const RawReply reply = raw_exchange(port, request_bytes("GET", target, "Bearer " + token), 30s);
    EXPECT_EQ(reply.status, 200) << target << reply.headers;
    return reply.headers.find("Transfer-Encoding: chunked") != std::string::npos ? dechunked(reply.body) : reply.body;
  };
  for (const auto& [what, format, target] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"breaths", "", "breaths.csv"},
           {"session", "", "session.csv"},
           {"events", "", "events"},
           {"imu", "", "imu"},
           {"imu", "ndjson", "imu?format=ndjson"},
           {"models", "", "models"},
       }) {
    SCOPED_TRACE(what + " " + format);
    const fs::path out = dir / ("export-" + what + format);
    std::vector<std::string> argv{"export", "--session", "1", "--what", what, "--out", out.string()};
    if (!format.empty()) argv.insert(argv.end(), {"--format", format});
    r = physio(argv);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string expected = served("/api/v1/sessions/1/" + target);
    EXPECT_GT(expected.size(), 10u);
    EXPECT_EQ(file_text(out), expected);
    EXPECT_NE(r.err.find(std::to_string(expected.size()) + " bytes written to " + out.string()), std::string::npos)
        << r.err;
  }
  // The athlete's export: one JSON document with the session in it.
  r = physio({"export", "--athlete", "1", "--out", (dir / "ann.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json ann = json::parse(file_text(dir / "ann.json"));
  json served_ann = json::parse(served("/api/v1/athletes/1/export"));
  // The two exports were made a moment apart: their exported_utc may differ by a second.
  ASSERT_TRUE(ann["exported_utc"].is_string() && served_ann["exported_utc"].is_string());
  ann.erase("exported_utc");
  served_ann.erase("exported_utc");
  EXPECT_EQ(ann, served_ann);
  EXPECT_EQ(ann["athlete"]["name"], "Ann");

  // Refused: the file it would replace stays as it was, and nothing is left beside it.
  const fs::path kept = dir / "kept.csv";
  std::ofstream(kept) << "keep me\n";
  r = physio({"export", "--session", "9", "--what", "breaths", "--out", kept.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("physio export: the daemon answered 404: "), std::string::npos) << r.err;
  r = run({PHYSIO_BIN, "export", "--session", "1", "--what", "imu", "--out", kept.string(), "--url", url, "--token",
           std::string(64, '0')});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("answered 401"), std::string::npos) << r.err;
  EXPECT_EQ(file_text(kept), "keep me\n");
  for (const fs::directory_entry& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();

  // Bad usage: exit 2, naming what is wrong.
  for (const auto& [argv, needle] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"export", "--session", "1", "--what", "blood", "--out", "x"}, "--what takes breaths"},
           {{"export", "--session", "1", "--what", "breaths", "--format", "ndjson", "--out", "x"}, "--format is for --what imu"},
           {{"export", "--session", "1", "--athlete", "1", "--out", "x"}, "one of them"},
           {{"export", "--session", "1", "--what", "imu"}, "--out FILE is needed"},
           {{"athletes", "zero"}, "positive integer"},
       }) {
    r = physio(argv);
    EXPECT_EQ(r.exit_code, 2) << needle;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  }
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(10s), 0);
}

}  // namespace
}  // namespace physiod::test
