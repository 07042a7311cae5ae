// Athletes, markers, session exports and erasure on the real physiod --simulate, over its
// REST API (issue 15): an athlete stored and edited, a session started for them by id
// (HRmax from the birth year), markers while it runs and after it stopped, the exports of
// the running and of the stopped session (breaths.csv read by the session CSV parser,
// session.csv refused until the end, events with the markers), the athlete's export, and
// the erasure: refused while the session runs or without cascade, then every row gone and
// the marker's text nowhere in the database file.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "model/signal/session_csv.h"
#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/raw_http.h"
#include "tests/support/sanitizers.h"
#include "tests/support/sqlite_rows.h"
#include "tests/support/temp_dir.h"
#include "tests/support/watch_client.h"

namespace physiod::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr double kSpeed = 10.0;  // session seconds per wall second
constexpr std::string_view kSecret = "felt dizzy at the third landing";

std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Whether the text is in the database file or its WAL.
bool in_database_files(const fs::path& db, std::string_view text) {
  for (const char* suffix : {"", "-wal"})
    if (file_text(db.string() + suffix).find(text) != std::string::npos) return true;
  return false;
}

std::string header(const RawReply& r, const std::string& name) {
  const auto at = r.headers.find(name + ": ");
  if (at == std::string::npos) return "";
  const auto from = at + name.size() + 2;
  return r.headers.substr(from, r.headers.find("\r\n", from) - from);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}


TEST(PhysiodRecords, AthletesMarkersExportsAndErasure) {
  TempDir dir;
  const fs::path db = dir.path() / "s.db";
  Process daemon({PHYSIOD_BIN, "--simulate", "--speed", std::to_string(kSpeed), "--db", db.string(), "--listen",
                  "127.0.0.1:0"});
  std::string url = daemon_url(daemon);
  ASSERT_FALSE(url.empty()) << daemon.output();
  url.pop_back();
  const TokenApi api(port_of(url), daemon_token(dir.path()));

  // An athlete, stored and edited; the session runs with what is stored at its start.
  RawReply r = api("POST", "/api/v1/athletes", R"({"name":"Bea","birth_year":1990,"mass_kg":60,"notes":"left knee"})");
  ASSERT_EQ(r.status, 201) << r.body;
  json a = json::parse(r.body);
  EXPECT_EQ(a["id"], 1);
  EXPECT_EQ(a["birth_year"], 1990);
  EXPECT_TRUE(a["hr_max_bpm"].is_null());
  r = api("PUT", "/api/v1/athletes/1", R"({"name":"Bea","birth_year":1990,"mass_kg":61,"notes":"left knee"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(json::parse(r.body)["mass_kg"], 61.0);
  EXPECT_EQ(api("PUT", "/api/v1/athletes/1", R"({"name":"Bea","weight":61})").status, 400);

  r = api("POST", "/api/v1/sessions", R"({"athlete_id":1})");
  ASSERT_EQ(r.status, 201) << r.body;
  json s = json::parse(r.body);
  const int year = static_cast<int>(
      std::chrono::year_month_day(std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now())).year());
  EXPECT_EQ(s["athlete"]["id"], 1);
  EXPECT_EQ(s["athlete"]["hr_max_source"], "age");
  EXPECT_NEAR(s["athlete"]["hr_max_bpm"].get<double>(), 205.8 - 0.685 * (year - 1990), 1e-9);  // seed eq. 5.1
  EXPECT_EQ(api("POST", "/api/v1/sessions", R"({"athlete_id":7})").status, 422);

  // A marker while it runs, at now; one after now is refused.
  s = wait_for_session(url, db, 1, 20s, [](const json& j) { return j["stored"]["breaths"] >= 3; });
  ASSERT_GE(s["stored"]["breaths"], 3) << s.dump();
  r = api("POST", "/api/v1/sessions/1/markers", json{{"text", kSecret}}.dump());
  ASSERT_EQ(r.status, 201) << r.body;
  const double marked_s = json::parse(r.body)["t_s"].get<double>();
  EXPECT_GT(marked_s, 0.0);
  r = api("POST", "/api/v1/sessions/1/markers", R"({"text":"later","t_s":50000})");
  EXPECT_EQ(r.status, 422) << r.body;

  // The running session's exports: what is stored so far, the state in a header.
  r = api("GET", "/api/v1/sessions/1/breaths.csv");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(header(r, "Physiod-Session-State"), "running") << r.headers;
  EXPECT_NE(header(r, "Content-Disposition").find("session-1-breaths.csv"), std::string::npos) << r.headers;
  signal::SessionCsv csv = signal::parse_session_csv(r.body);
  ASSERT_EQ(csv.status, signal::CsvStatus::ok) << csv.message;
  ASSERT_NE(csv.find("vo2_ml_min"), nullptr);
  ASSERT_NE(csv.find("phase"), nullptr);
  EXPECT_GE(csv.find("vo2_ml_min")->series.t_s.size(), 3u);
  EXPECT_EQ(csv.find("phase")->series.value.front(), 0.0) << "rest's code at the start";
  EXPECT_EQ(api("GET", "/api/v1/sessions/1/session.csv").status, 409);
  r = api("GET", "/api/v1/sessions/1/models/vo2");
  EXPECT_EQ(r.status, 404) << "no live model before its warm-up";
  EXPECT_NE(r.body.find("no vo2 model yet"), std::string::npos) << r.body;
  r = api("GET", "/api/v1/sessions/1/models");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(json::parse(r.body)["live"].size(), 0u);
  EXPECT_EQ(api("DELETE", "/api/v1/sessions/1").status, 409);
  EXPECT_EQ(api("DELETE", "/api/v1/athletes/1?cascade=true").status, 409);

  ASSERT_EQ(api("POST", "/api/v1/sessions/1/stop").status, 200);
  s = wait_for_session(url, db, 1, 10s, [](const json& j) { return j["state"] == "stopped"; });
  ASSERT_EQ(s["state"], "stopped") << s.dump();
  // After the stop: a marker needs its time, within the session.
  EXPECT_EQ(api("POST", "/api/v1/sessions/1/markers", R"({"text":"changed staircase"})").status, 422);
  r = api("POST", "/api/v1/sessions/1/markers", R"({"text":"changed staircase","t_s":1.5})");
  ASSERT_EQ(r.status, 201) << r.body;

  // The stopped session's exports. Every stored breath is in breaths.csv, each with its verdict.
  r = api("GET", "/api/v1/sessions/1/breaths.csv");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(header(r, "Physiod-Session-State"), "stopped");
  csv = signal::parse_session_csv(r.body);
  ASSERT_EQ(csv.status, signal::CsvStatus::ok) << csv.message;
  const std::string breaths = query(db, "SELECT count(*) FROM breaths WHERE session_id = 1").at(0);
  ASSERT_EQ(csv.texts.size(), 3u);
  EXPECT_EQ(csv.texts[1].name, "verdict");
  EXPECT_EQ(std::to_string(csv.texts[1].value.size()), breaths);
  r = api("GET", "/api/v1/sessions/1/session.csv");
  ASSERT_EQ(r.status, 200) << r.body;
  csv = signal::parse_session_csv(r.body);
  ASSERT_EQ(csv.status, signal::CsvStatus::ok) << csv.message;
  EXPECT_NE(csv.find("vo2_ml_min_kg"), nullptr) << "per kg: the mass is known";
  r = api("GET", "/api/v1/sessions/1/events");
  ASSERT_EQ(r.status, 200);
  const json events = json::parse(r.body)["events"];
  std::vector<std::pair<double, std::string>> markers;
  long long last_seq = 0;
  for (const json& e : events) {
    EXPECT_GT(e["seq"].get<long long>(), last_seq);
    last_seq = e["seq"].get<long long>();
    if (e["class"] == "marker") markers.emplace_back(e["t_s"].get<double>(), e["payload"]["text"].get<std::string>());
  }
  ASSERT_EQ(markers.size(), 2u) << r.body.substr(0, 2000);
  EXPECT_EQ(markers[0], (std::pair<double, std::string>{marked_s, std::string(kSecret)}));
  EXPECT_EQ(markers[1], (std::pair<double, std::string>{1.5, "changed staircase"}));

  // The raw IMU, streamed (chunked): every stored sample, once, in order, at rest |a| = g.
  r = api("GET", "/api/v1/sessions/1/imu");
  ASSERT_EQ(r.status, 200) << r.headers;
  EXPECT_EQ(header(r, "Transfer-Encoding"), "chunked") << r.headers;
  const std::string samples = query(db, "SELECT total(sample_count) FROM imu_chunks WHERE session_id = 1").at(0);
  {
    const std::vector<std::string> lines = lines_of(dechunked(r.body));
    ASSERT_FALSE(lines.empty());
    EXPECT_EQ(lines[0].substr(0, 14), "t_s,sequence,a");
    EXPECT_EQ(std::to_string(lines.size() - 1) + ".0", samples);
    double last_t = -1.0;
    std::vector<double> norms;
    for (std::size_t i = 1; i < lines.size(); ++i) {
      std::vector<double> v;
      std::stringstream cells(lines[i]);
      for (std::string c; std::getline(cells, c, ',');) v.push_back(std::stod(c));
      ASSERT_EQ(v.size(), 14u) << lines[i];
      EXPECT_GT(v[0], last_t) << lines[i];
      last_t = v[0];
      if (v[0] < 5.0) norms.push_back(std::hypot(v[2], v[3], v[4]));  // the rest at the start
    }
    ASSERT_FALSE(norms.empty());
    std::nth_element(norms.begin(), norms.begin() + norms.size() / 2, norms.end());
    EXPECT_NEAR(norms[norms.size() / 2], 9.81, 0.3) << "median |a| at rest, m/s^2";
  }
  r = api("GET", "/api/v1/sessions/1/imu?format=ndjson");
  ASSERT_EQ(r.status, 200);
  {
    const std::vector<std::string> lines = lines_of(dechunked(r.body));
    EXPECT_EQ(std::to_string(lines.size()) + ".0", samples);
    const json first = json::parse(lines.at(0));
    EXPECT_EQ(first["accel_mps2"].size(), 3u);
    EXPECT_TRUE(first.contains("sequence"));
  }
  EXPECT_EQ(api("GET", "/api/v1/sessions/1/imu?format=xml").status, 400);
  EXPECT_EQ(api("GET", "/api/v1/sessions/9/imu").status, 404);

  // Everything stored about the athlete.
  r = api("GET", "/api/v1/athletes/1/export");
  ASSERT_EQ(r.status, 200);
  const json x = json::parse(r.body);
  EXPECT_EQ(x["format"], "physiod-athlete-export");
  EXPECT_EQ(x["athlete"]["notes"], "left knee");
  ASSERT_EQ(x["sessions"].size(), 1u);
  EXPECT_EQ(std::to_string(x["sessions"][0]["breaths"].size()), breaths);
  EXPECT_EQ(x["sessions"][0]["events"].size(), events.size());
  EXPECT_TRUE(x["sessions"][0]["grid_csv"].is_string());
  EXPECT_EQ(std::to_string(x["sessions"][0]["imu"]["chunks"].get<long long>()),
            query(db, "SELECT count(*) FROM imu_chunks WHERE session_id = 1").at(0));

  // Erasure: only with cascade; then nothing of theirs is left, not even in free pages.
  EXPECT_TRUE(in_database_files(db, kSecret)) << "the search can find the marker";
  r = api("DELETE", "/api/v1/athletes/1");
  EXPECT_EQ(r.status, 409) << r.body;
  EXPECT_NE(r.body.find("cascade=true"), std::string::npos) << r.body;
  r = api("DELETE", "/api/v1/athletes/1?cascade=true");
  EXPECT_EQ(r.status, 204) << r.body;
  EXPECT_EQ(api("GET", "/api/v1/sessions/1").status, 404);
  EXPECT_EQ(api("GET", "/api/v1/athletes/1").status, 404);
  EXPECT_EQ(api("DELETE", "/api/v1/sessions/1").status, 404);
  daemon.signal(SIGTERM);
  ASSERT_EQ(daemon.wait(10s), 0) << daemon.output();
  for (const char* table : {"athletes", "sessions", "breaths", "events", "imu_chunks", "model_snapshots", "models",
                            "session_grids"})
    EXPECT_EQ(query(db, std::string("SELECT count(*) FROM ") + table).at(0), "0") << table;
  EXPECT_FALSE(in_database_files(db, kSecret));
}

// Another process holds the database's write lock (an operator's sqlite3, a stuck tool)
// for longer than physiod waits (2 s, db/database.cpp): a write is 503 with Retry-After,
// not a 500 and not a hang; reads go on (WAL readers do not wait for the writer); once the
// lock is gone the same write succeeds.
TEST(PhysiodRecords, ALockedDatabaseIs503AndTheWriteSucceedsOnceItIsFree) {
  TempDir dir;
  const fs::path db = dir.path() / "s.db";
  Process daemon({PHYSIOD_BIN, "--simulate", "--db", db.string(), "--listen", "127.0.0.1:0"});
  std::string url = daemon_url(daemon);
  ASSERT_FALSE(url.empty()) << daemon.output();
  url.pop_back();
  const TokenApi api(port_of(url), daemon_token(dir.path()));
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(other);
  RawReply r = api("POST", "/api/v1/athletes", R"({"name":"Bea"})");
  EXPECT_EQ(r.status, 503) << r.body;
  EXPECT_EQ(header(r, "Retry-After"), "5") << r.headers;
  EXPECT_NE(r.body.find("database is locked"), std::string::npos) << r.body;
  EXPECT_EQ(api("GET", "/api/v1/athletes").status, 200);
  ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(other);
  r = api("POST", "/api/v1/athletes", R"({"name":"Bea"})");
  EXPECT_EQ(r.status, 201) << r.body;
  const json health = json::parse(raw_get(port_of(url), "/api/v1/health").body);
  EXPECT_EQ(health["faults"]["http_internal_errors"], 0) << health.dump();
}

// The daemon's resident memory (VmRSS, kB), from /proc.
long rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.starts_with("VmRSS:")) return std::stol(line.substr(6));
  return -1;
}

// The raw IMU download of a whole session, read by a client that reads slowly (16 KB every
// 5 ms through a 16-KB receive buffer, about 3 MB/s): it streams, and the daemon's
// resident memory grows by less than 10 MB while it does (issue 15). The session lasts
// PHYSIOD_IMU_EXPORT_SESSION_S session seconds (default 60; bench/imu_export_study runs
// the 12-minute session, 720) at 10 times real time, the IMU at 1125 Hz (imu.rate_hz).
TEST(PhysiodRecords, TheImuDownloadOfAWholeSessionReadSlowlyStreamsInBoundedMemory) {
  const char* env = std::getenv("PHYSIOD_IMU_EXPORT_SESSION_S");
  // Under the sanitizers a shorter session, slower (the simulation at 1125 Hz must keep up),
  // and no memory figure: ASan's quarantine keeps freed blocks resident by design.
  const double session_s = env ? std::stod(env) : (kSanitized ? 20.0 : 60.0);
  const double speed = kSanitized ? 2.0 : kSpeed;
  constexpr double kRateHz = 1125.0;
  TempDir dir;
  const fs::path db = dir.path() / "s.db";
  std::ofstream(dir.path() / "physiod.json") << R"({"imu": {"rate_hz": 1125}})";
  Process daemon({PHYSIOD_BIN, "--simulate", "--speed", std::to_string(speed), "--config",
                  (dir.path() / "physiod.json").string(), "--db", db.string(), "--listen", "127.0.0.1:0"});
  std::string url = daemon_url(daemon);
  ASSERT_FALSE(url.empty()) << daemon.output();
  url.pop_back();
  const std::string token = daemon_token(dir.path());
  const TokenApi api(port_of(url), token);
  ASSERT_EQ(api("POST", "/api/v1/sessions", R"({"athlete":{"name":"Ann","age_years":30}})").status, 201);
  std::this_thread::sleep_for(std::chrono::duration<double>(session_s / speed));
  ASSERT_EQ(api("POST", "/api/v1/sessions/1/stop").status, 200);
  const json s = wait_for_session(url, db, 1, 60s, [](const json& j) { return j["state"] == "stopped"; });
  ASSERT_EQ(s["state"], "stopped") << s.dump();
  const long long samples = std::llround(std::stod(query(db, "SELECT total(sample_count) FROM imu_chunks").at(0)));
  ASSERT_GT(samples, static_cast<long long>(0.9 * kRateHz * session_s)) << "the IMU at 1125 Hz";

  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  const int small = 16 << 10;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port_of(url)));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string req = request_bytes("GET", "/api/v1/sessions/1/imu", "Bearer " + token);
  ASSERT_EQ(::send(fd, req.data(), req.size(), 0), static_cast<ssize_t>(req.size()));
  const long before_kb = rss_kb(daemon.pid());
  long peak_kb = before_kb;
  std::string received;
  char buf[16 << 10];
  const auto started = std::chrono::steady_clock::now();
  for (std::size_t reads = 0;; ++reads) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    received.append(buf, static_cast<std::size_t>(n));
    if (reads % 20 == 0) peak_kb = std::max(peak_kb, rss_kb(daemon.pid()));
    std::this_thread::sleep_for(5ms);
  }
  ::close(fd);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const auto head_end = received.find("\r\n\r\n");
  ASSERT_NE(head_end, std::string::npos);
  const std::string body = dechunked(received.substr(head_end + 4));
  const long long lines = static_cast<long long>(std::count(body.begin(), body.end(), '\n'));
  EXPECT_EQ(lines, samples + 1) << "every sample and the header";
  std::printf("[ measured ] IMU download, %.0f-s session, %lld samples, %.1f MB in %.1f s: daemon RSS %ld kB "
              "before, peak %ld kB (+%.1f MB)\n",
              session_s, samples, static_cast<double>(received.size()) / 1e6, took_s, before_kb, peak_kb,
              static_cast<double>(peak_kb - before_kb) / 1024.0);
  if (!kSanitized) {
    EXPECT_LT(peak_kb - before_kb, 10 * 1024) << "kB";
  }
}

}  // namespace
}  // namespace physiod::test
