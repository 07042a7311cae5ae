// The real physiod under a storm of mutated requests (issue 13): a few thousand ordinary
// requests, each mutated (bytes flipped, inserted, deleted, duplicated; a long header; a
// chunked body, bogus or not; bytes that are not UTF-8 in the target; garbage after a
// WebSocket upgrade), sent one per connection over loopback, from a documented seed.
// The daemon must answer every parseable reply with a JSON error body that is valid
// UTF-8, stay alive, keep answering health, catch no exception at all (the boundaries of
// http_session.h are a safety net, not a path these inputs may take), and, in the release
// build, not grow its resident memory by more than 5 MB after a warm-up.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/text/utf8.h"
#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/raw_http.h"
#include "tests/support/rng.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr std::uint64_t kSeed = 13;      // the storm's Rng64 seed
constexpr int kRequests = 3000;
constexpr int kWarmup = 500;             // requests before the first RSS reading
constexpr long kRssGrowthLimitKb = 5 * 1024;

const std::string kUpgrade =
    "GET /api/v1/watch HTTP/1.1\r\nHost: gateway\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";

// What a dashboard, curl or a script sends.
const std::vector<std::string> kSeeds = {
    "GET /api/v1/health HTTP/1.1\r\nHost: gateway\r\nUser-Agent: curl/7.88\r\nAccept: */*\r\n\r\n",
    "HEAD / HTTP/1.1\r\nHost: gateway\r\n\r\n",
    "GET /index.html?v=3 HTTP/1.1\r\nHost: gateway\r\nAccept-Encoding: gzip\r\n\r\n",
    "GET /api/v1/nothing HTTP/1.1\r\nHost: gateway\r\n\r\n",
    "GET /%2e%2e/etc/passwd HTTP/1.1\r\nHost: gateway\r\n\r\n",
    "POST /api/v1/health HTTP/1.1\r\nHost: gateway\r\nContent-Type: application/json\r\nContent-Length: 13\r\n\r\n"
    "{\"a\": \"b\\u00e9\"}",
    "POST /api/v1/sessions HTTP/1.1\r\nHost: gateway\r\nTransfer-Encoding: chunked\r\n\r\n4\r\n{\"a\"\r\n3\r\n:1}\r\n0\r\n\r\n",
    "GET /api/v1/health HTTP/1.1\r\nHost: gateway\r\n\r\nGET /app.js HTTP/1.1\r\nHost: gateway\r\n\r\n",
    kUpgrade,
};

std::string mutate(std::string s, Rng64& rng) {
  const int ops = rng.integer(1, 3);
  for (int k = 0; k < ops; ++k) {
    const int pos = s.empty() ? 0 : rng.integer(0, static_cast<int>(s.size()) - 1);
    switch (rng.integer(0, 7)) {
      case 0:  // flip a byte
        if (!s.empty()) s[pos] = static_cast<char>(rng.integer(0, 255));
        break;
      case 1: {  // insert random bytes
        std::string b;
        for (int i = rng.integer(1, 8); i > 0; --i) b.push_back(static_cast<char>(rng.integer(0, 255)));
        s.insert(pos, b);
        break;
      }
      case 2:  // delete a span
        s.erase(pos, rng.integer(1, 16));
        break;
      case 3:  // duplicate a span
        s.insert(pos, s.substr(pos, rng.integer(1, 32)));
        break;
      case 4: {  // a long header, sometimes over the 16-KiB header limit
        const auto eol = s.find("\r\n");
        if (eol != std::string::npos)
          s.insert(eol + 2, "X-Long: " + std::string(rng.integer(500, 20000), 'a') + "\r\n");
        break;
      }
      case 5: {  // a chunked body: sizes right, wrong, or not hex
        std::string body = "POST /api/v1/health HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n";
        for (int c = rng.integer(1, 4); c > 0; --c) {
          const int n = rng.integer(0, 40);
          const int told = rng.uniform() < 0.7 ? n : rng.integer(0, 100);
          char hex[16];
          std::snprintf(hex, sizeof hex, rng.uniform() < 0.9 ? "%x" : "%xg;ext", told);
          body += std::string(hex) + "\r\n" + std::string(n, 'x') + "\r\n";
        }
        if (rng.uniform() < 0.8) body += "0\r\n\r\n";
        s = body;
        break;
      }
      case 6: {  // a byte that is not UTF-8 (or a control byte) in the target
        const auto sp = s.find(' ');
        if (sp != std::string::npos) s.insert(sp + 2, 1, static_cast<char>(rng.integer(0, 1) ? rng.integer(0x80, 0xFF) : rng.integer(1, 31)));
        break;
      }
      case 7: {  // garbage after a WebSocket upgrade
        s = kUpgrade;
        for (int i = rng.integer(1, 200); i > 0; --i) s.push_back(static_cast<char>(rng.integer(0, 255)));
        break;
      }
    }
  }
  return s;
}

long rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.starts_with("VmRSS:")) return std::stol(line.substr(6));
  return -1;
}

TEST(PhysiodRequestStorm, ThousandsOfMutatedRequestsLeaveItServing) {
  TempDir dir;
  fs::create_directories(dir / "web");
  write_file(dir / "web" / "index.html", "<!doctype html><title>t</title>");
  write_file(dir / "web" / "app.js", "let x = 1;");
  write_file(dir / "physiod.json", nlohmann::json{{"web_root", (dir / "web").string()}}.dump());
  Process p({PHYSIOD_BIN, "--config", (dir / "physiod.json").string(), "--db", (dir / "s.db").string(), "--listen",
             "127.0.0.1:0", "--simulate"});
  const std::string url = daemon_url(p);
  ASSERT_FALSE(url.empty()) << p.output();
  const int port = std::atoi(url.c_str() + url.rfind(':') + 1);
  ASSERT_GT(port, 0) << url;
  // The RSS baseline needs the daemon in its steady state: both simulated devices
  // streaming (the simulated ankle is computed at start and holds a few MB).
  for (const char* device : {"imu", "gas"}) {
    const nlohmann::json d =
        wait_for_device(url, device, 60s, [](const nlohmann::json& j) { return j.value("state", "") == "streaming"; });
    ASSERT_EQ(d.value("state", ""), "streaming") << device << ": " << d.dump();
  }

  Rng64 rng(kSeed);
  long rss_after_warmup = -1;
  int replies = 0, statuses[6] = {};
  for (int i = 0; i < kRequests; ++i) {
    if (i == kWarmup) rss_after_warmup = rss_kb(p.pid());
    const std::string req = mutate(kSeeds[static_cast<std::size_t>(i) % kSeeds.size()], rng);
    const RawReply r = raw_exchange(port, req, 2000ms, AfterSend::half_close);
    if (r.status == 0) continue;  // closed without a reply (e.g. a watch that ended)
    ++replies;
    ++statuses[std::min(r.status / 100, 5)];
    // The first reply's body (pipelined requests get several replies), by its Content-Length.
    const auto cl = r.headers.find("Content-Length: ");
    const std::string body = cl == std::string::npos ? r.body : r.body.substr(0, std::stoul(r.headers.substr(cl + 16)));
    if (r.headers.find("Content-Type: application/json") != std::string::npos && !body.empty()) {
      ASSERT_TRUE(text::is_valid_utf8(body)) << "request " << i << ": " << text::escape_for_line(req);
      ASSERT_FALSE(nlohmann::json::parse(body, nullptr, false).is_discarded())
          << "request " << i << ": " << text::escape_for_line(req) << "\n" << text::escape_for_line(r.body);
    }
    if (i % 500 == 499) {
      ASSERT_EQ(raw_get(port, "/api/v1/health").status, 200) << "after request " << i;
    }
  }
  const long rss_end = rss_kb(p.pid());

  const RawReply h = raw_get(port, "/api/v1/health");
  ASSERT_EQ(h.status, 200) << "the daemon is alive after " << kRequests << " requests\n" << p.output();
  const nlohmann::json faults = nlohmann::json::parse(h.body)["faults"];
  EXPECT_EQ(faults["http_internal_errors"], 0) << faults.dump();
  EXPECT_EQ(faults["event_loop_exceptions"], 0) << faults.dump();
  EXPECT_EQ(faults["watch_errors"], 0) << faults.dump();
  EXPECT_GT(faults["http_malformed"].get<int>(), kRequests / 10) << "the mutations reach the parser's refusals";
  EXPECT_GT(replies, kRequests / 2);
  std::printf("storm: %d requests (seed %llu), %d replies: 1xx %d, 2xx %d, 3xx %d, 4xx %d, 5xx %d; "
              "faults %s; RSS %ld kB after %d, %ld kB after %d\n",
              kRequests, static_cast<unsigned long long>(kSeed), replies, statuses[1], statuses[2], statuses[3],
              statuses[4], statuses[5], faults.dump().c_str(), rss_after_warmup, kWarmup, rss_end, kRequests);
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
  // Release only: the sanitizers' allocators keep freed memory in quarantine.
  EXPECT_LE(rss_end - rss_after_warmup, kRssGrowthLimitKb) << "RSS grew from " << rss_after_warmup << " kB";
#endif
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(10s), 0) << p.output();
  EXPECT_EQ(p.output().find("<3>"), std::string::npos) << p.output();
}

}  // namespace
}  // namespace physiod::test
