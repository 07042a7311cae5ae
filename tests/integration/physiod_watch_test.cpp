// The WebSocket watch of the real physiod binary (api/watch_hub.h, DESIGN.md's frames),
// read with a Boost.Beast client over a real socket: with --simulate, the first frame is
// "version", then the devices' current "status" frames, then live "imu" frames at about
// 10 Hz (t_s increasing, |accel| about g: the simulated athlete stands first) and the
// simulated analyser's "breath" frames; every frame is one JSON object with a "class".
// A plain GET of the watch gets 426 with an Upgrade header; a second client gets the
// same start; a client that goes away does not disturb the daemon; a client that switches
// the imu frames off gets none after the answer.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/raw_http.h"
#include "tests/support/temp_dir.h"
#include "tests/support/watch_client.h"

namespace physiod::test {
namespace {


TEST(PhysiodWatch, VersionThenStatusThenLiveImuAndBreathFrames) {
  TempDir dir;
  Process p({PHYSIOD_BIN, "--db", (dir / "s.db").string(), "--listen", "127.0.0.1:0", "--simulate"});
  const std::string url = daemon_url(p);
  ASSERT_FALSE(url.empty()) << p.output();
  const int port = port_of(url);
  // Let both devices stream first, so that their status frames are kept.
  const auto streaming = [](const nlohmann::json& d) { return d.is_object() && d["state"] == "streaming"; };
  ASSERT_TRUE(streaming(wait_for_device(url, "imu", std::chrono::seconds(20), streaming))) << p.output();
  ASSERT_TRUE(streaming(wait_for_device(url, "gas", std::chrono::seconds(20), streaming))) << p.output();

  WatchClient client(port);
  const std::vector<nlohmann::json> frames = client.read_for(std::chrono::milliseconds(10000));
  ASSERT_GE(frames.size(), 3u);
  for (const nlohmann::json& f : frames) ASSERT_TRUE(f.is_object() && f.contains("class")) << f.dump();
  EXPECT_EQ(frames[0]["class"], "version");
  EXPECT_EQ(frames[0]["release"], "0.1.0");
  EXPECT_EQ(frames[0]["proto_major"], 1);
  // The kept status frames come next, one per device, before anything live.
  std::map<std::string, std::string> states;
  std::size_t i = 1;
  for (; i < frames.size() && frames[i]["class"] == "status"; ++i) states[frames[i]["device"]] = frames[i]["state"];
  EXPECT_EQ(states["imu"], "streaming");
  EXPECT_EQ(states["gas"], "streaming");

  std::size_t imu = 0, breaths = 0;
  double last_t = -1.0;
  for (; i < frames.size(); ++i) {
    const nlohmann::json& f = frames[i];
    if (f["class"] == "imu") {
      ++imu;
      const double t = f["t_s"];
      EXPECT_GT(t, last_t);
      last_t = t;
      const double ax = f["accel_mps2"][0], ay = f["accel_mps2"][1], az = f["accel_mps2"][2];
      EXPECT_NEAR(std::sqrt(ax * ax + ay * ay + az * az), 9.80665, 0.5) << f.dump();
    } else if (f["class"] == "breath") {
      ++breaths;
      EXPECT_GT(f["vo2_ml_min"].get<double>(), 0.0) << f.dump();
    }
  }
  // 10 Hz for 10 s (loose: the machine is shared).
  EXPECT_GE(imu, 50u);
  EXPECT_LE(imu, 120u);
  EXPECT_GE(breaths, 1u);  // a resting athlete breathes every 3-5 s
  std::printf("[ measured ] watch, 10 s: %zu frames, %zu imu, %zu breath\n", frames.size(), imu, breaths);

  // What a client sends is answered on its connection, which stays open: a ping its pong,
  // anything else an error frame.
  client.send("not json at all");
  client.send(R"({"class":"ping","id":7})");
  client.send(R"({"class":"ping"})", false);
  std::vector<nlohmann::json> answers;
  for (const nlohmann::json& f : client.read_for(std::chrono::milliseconds(1500)))
    if (f["class"] == "error" || f["class"] == "pong") answers.push_back(f);
  ASSERT_EQ(answers.size(), 3u);
  EXPECT_EQ(answers[0]["class"], "error");
  EXPECT_NE(answers[0]["message"].get<std::string>().find("not JSON"), std::string::npos);
  EXPECT_EQ(answers[1], nlohmann::json::parse(R"({"class":"pong","id":7})"));
  EXPECT_EQ(answers[2]["class"], "error");

  // A second client gets the same start; the first one leaving changes nothing for it.
  WatchClient second(port);
  client.close();
  const std::vector<nlohmann::json> again = second.read_for(std::chrono::milliseconds(1000));
  ASSERT_FALSE(again.empty());
  EXPECT_EQ(again[0]["class"], "version");
  // It switches the 10-Hz imu frames off: the answer says so, and none come after it.
  second.send(R"({"class":"watch","imu":false})");
  nlohmann::json answer;
  while ((answer = second.read(1)[0]).value("class", "") != "watch") {
  }
  EXPECT_EQ(answer["imu"], false);
  EXPECT_EQ(answer["breath"], true);
  std::size_t imu_after = 0;
  for (const nlohmann::json& f : second.read_until_quiet(std::chrono::milliseconds(1500))) imu_after += f["class"] == "imu";
  EXPECT_EQ(imu_after, 0u);

  // A plain GET of the watch: 426 and how to ask.
  const RawReply r = raw_get(port, "/api/v1/watch");
  EXPECT_EQ(r.status, 426);
  EXPECT_NE(r.headers.find("Upgrade: websocket"), std::string::npos) << r.headers;

  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(std::chrono::seconds(3)), 0);
}

}  // namespace
}  // namespace physiod::test
