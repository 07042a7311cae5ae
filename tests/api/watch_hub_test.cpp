// The WebSocket watch's shared state (api/watch_hub.h) without sockets: what a joining
// client is given first (the version frame, then the latest status frame of each device,
// the older ones replaced), and the counts of frames and clients.
#include "api/watch_hub.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace physiod::api {
namespace {

std::vector<std::string> texts(const std::vector<std::shared_ptr<const std::string>>& frames) {
  std::vector<std::string> out;
  for (const auto& f : frames) out.push_back(*f);
  return out;
}

TEST(WatchHub, AJoiningClientGetsTheVersionThenTheLatestStatusOfEachDevice) {
  WatchHub hub(R"({"class":"version"})");
  hub.publish(R"({"class":"imu"})");  // nobody listening: published, sent to no one
  hub.publish_status("imu", R"({"class":"status","device":"imu","state":"connecting"})");
  hub.publish_status("gas", R"({"class":"status","device":"gas","state":"streaming"})");
  hub.publish_status("imu", R"({"class":"status","device":"imu","state":"streaming"})");

  const std::vector<std::string> first = texts(hub.join(nullptr));
  ASSERT_EQ(first.size(), 3u);
  EXPECT_EQ(first[0], R"({"class":"version"})");
  EXPECT_EQ(first[1], R"({"class":"status","device":"gas","state":"streaming"})");
  EXPECT_EQ(first[2], R"({"class":"status","device":"imu","state":"streaming"})");
  EXPECT_EQ(hub.clients(), 1u);
  EXPECT_EQ(hub.counters().frames_published, 4u);
  EXPECT_EQ(hub.counters().clients_joined, 1u);

  hub.publish(R"({"class":"imu"})");  // the joined session has expired: skipped, not an error
  hub.leave(nullptr);
  EXPECT_EQ(hub.clients(), 0u);
  EXPECT_EQ(hub.counters().frames_published, 5u);
}

}  // namespace
}  // namespace physiod::api
