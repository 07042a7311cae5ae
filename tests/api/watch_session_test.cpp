// One watch connection against a real Listener on a loopback port (api/watch_session.h):
// a client takes only the classes it selects; a client that stops reading loses frames
// (the others lose none), is told how many when it reads again (received + dropped =
// published, exactly), and is closed once nothing could be written to it for the stall
// timeout, the others served on.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <chrono>
#include <future>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tests/api/fixed_backend.h"
#include "tests/api/loopback_server.h"
#include "tests/support/temp_dir.h"
#include "tests/support/watch_client.h"

namespace physiod::api {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// A stall timeout short enough for a unit test of it; the others keep the daemon's, 10 s.
constexpr auto kStall = 1000ms;
// Frames of 2 KB enough to overflow a paused client: its queue of kWatchMaxQueued frames
// and its sockets' buffers (kWatchSendBufferBytes, doubled by the kernel, and the client's
// small receive buffer) hold about 1100 of 3000 frames (6 MB; the kernel's default send
// buffer, autotuned to a few MB, held 2400). Sent in bursts of 50 every 20 ms (5 MB/s),
// which a reading client keeps up with, under the sanitizers too.
constexpr int kOverflow = 3000;

void publish_overflow(WatchHub& hub) {
  for (int i = 0; i < kOverflow; ++i) {
    hub.publish(WatchClass::breath, json{{"class", "breath"}, {"n", i}, {"pad", std::string(2000, 'x')}}.dump());
    if (i % 50 == 49) std::this_thread::sleep_for(20ms);
  }
}

class Server {
 public:
  explicit Server(std::chrono::milliseconds stall_timeout = ServerOptions{}.watch_stall_timeout)
      : server_(backend_, dir_.path(), options_with(stall_timeout)) {}
  int port() const { return server_.port(); }
  WatchHub& hub() { return server_.hub(); }
  bool logged(const std::string& needle) { return server_.logged(needle); }
  // Waits (5 s at most) until the hub has `n` clients.
  bool clients_become(std::size_t n) {
    for (auto end = std::chrono::steady_clock::now() + 5s; std::chrono::steady_clock::now() < end;
         std::this_thread::sleep_for(10ms))
      if (hub().clients() == n) return true;
    return false;
  }

 private:
  static ServerOptions options_with(std::chrono::milliseconds stall_timeout) {
    ServerOptions o;
    o.watch_stall_timeout = stall_timeout;
    return o;
  }
  test::TempDir dir_;
  FixedBackend backend_;
  test_support::LoopbackServer server_;
};

std::string numbered(WatchClass cls, int n) { return json{{"class", to_string(cls)}, {"n", n}}.dump(); }

std::vector<json> of_class(const std::vector<json>& frames, const std::string& cls) {
  std::vector<json> out;
  for (const json& f : frames)
    if (f.is_object() && f.value("class", "") == cls) out.push_back(f);
  return out;
}

TEST(WatchSession, AClientTakesOnlyTheClassesItSelects) {
  Server server;
  test::WatchClient client(server.port());
  ASSERT_EQ(client.read(1).front()["class"], "version");
  client.send(R"({"class":"watch","imu":false,"stride":false})");
  const std::vector<json> answer = client.read(1);
  EXPECT_EQ(answer[0]["class"], "watch");
  EXPECT_EQ(answer[0]["imu"], false);
  EXPECT_EQ(answer[0]["breath"], true);

  for (int i = 0; i < 10; ++i) {
    server.hub().publish(WatchClass::imu, numbered(WatchClass::imu, i));
    server.hub().publish(WatchClass::breath, numbered(WatchClass::breath, i));
    server.hub().publish(WatchClass::stride, numbered(WatchClass::stride, i));
  }
  client.send(R"({"class":"watch","imu":true})");
  // The ten breaths, then the answer: the imu and stride frames were skipped.
  std::vector<json> frames = client.read(11);
  EXPECT_EQ(of_class(frames, "breath").size(), 10u);
  EXPECT_EQ(frames.back()["class"], "watch");
  EXPECT_EQ(frames.back()["imu"], true);
  server.hub().publish(WatchClass::imu, numbered(WatchClass::imu, 10));
  frames = client.read_until_quiet(300ms);
  ASSERT_EQ(frames.size(), 1u) << "the imu frame after it was switched on again";
  EXPECT_EQ(frames[0]["n"], 10);
}

TEST(WatchSession, AClientThatStopsReadingLosesFramesIsToldHowManyAndTheOthersLoseNone) {
  Server server;
  test::WatchClient reader(server.port());
  test::WatchClient paused(server.port(), 4096);
  ASSERT_TRUE(server.clients_become(2));

  constexpr int kFrames = kOverflow;
  std::future<std::vector<json>> read = std::async(std::launch::async, [&] { return reader.read_until_quiet(2000ms); });
  publish_overflow(server.hub());
  std::this_thread::sleep_for(500ms);  // paused, within the stall timeout
  // A quiet 3 s ends it: a loaded machine (the tests run two at a time) can pause the
  // server for a fraction of a second.
  const std::vector<json> got = paused.read_until_quiet(3000ms);

  const std::vector<json> all = read.get();
  const std::vector<json> all_breaths = of_class(all, "breath");
  ASSERT_EQ(all_breaths.size(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) ASSERT_EQ(all_breaths[i]["n"], i) << "in order, none lost";
  EXPECT_TRUE(of_class(all, "error").empty());

  const std::vector<json> breaths = of_class(got, "breath"), errors = of_class(got, "error");
  ASSERT_EQ(errors.size(), 1u);
  const std::uint64_t dropped = errors[0]["dropped"].get<std::uint64_t>();
  EXPECT_GT(dropped, 0u);
  EXPECT_NE(errors[0]["message"].get<std::string>().find("frames were dropped"), std::string::npos);
  EXPECT_EQ(breaths.size() + dropped, static_cast<std::size_t>(kFrames)) << "every frame received or counted";
  std::cout << "[ measured ] paused client: " << breaths.size() << " frames received, " << dropped << " dropped\n";
  EXPECT_EQ(server.hub().counters().frames_dropped, dropped);
  for (std::size_t i = 1; i < breaths.size(); ++i) EXPECT_LT(breaths[i - 1]["n"], breaths[i]["n"]);
  EXPECT_FALSE(paused.closed());
}

TEST(WatchSession, AClientNothingCanBeWrittenToIsClosedAfterTheStallTimeoutAndTheOthersServedOn) {
  Server server(kStall);
  test::WatchClient reader(server.port());
  test::WatchClient paused(server.port(), 4096);
  ASSERT_TRUE(server.clients_become(2));
  std::future<std::vector<json>> read = std::async(std::launch::async, [&] { return reader.read_until_quiet(3000ms); });
  // More than the paused client's socket buffers hold (as above), then a frame every
  // 50 ms for three stall timeouts: its writes stop, and it is closed.
  publish_overflow(server.hub());
  const auto start = std::chrono::steady_clock::now();
  int n = kOverflow;
  while (std::chrono::steady_clock::now() - start < 3 * kStall) {
    server.hub().publish(WatchClass::breath, numbered(WatchClass::breath, n++));
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(server.hub().clients(), 1u) << "the paused client was closed";
  EXPECT_TRUE(server.logged("nothing could be written to it for 1000 ms"));
  paused.read_until_quiet(500ms);
  EXPECT_TRUE(paused.closed());
  EXPECT_EQ(of_class(read.get(), "breath").size(), static_cast<std::size_t>(n)) << "the reader got every frame";
}

}  // namespace
}  // namespace physiod::api
