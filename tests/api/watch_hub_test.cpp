// The WebSocket watch's shared state (api/watch_hub.h) without sockets: what a joining
// client is given first (the version frame, then the latest kept frame of each key, the
// older ones replaced, the session's forgotten at the next session), and the counts of
// frames and clients.
#include "api/watch_hub.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace physiod::api {
namespace {

std::vector<std::string> texts(const std::vector<SharedFrame>& frames) {
  std::vector<std::string> out;
  for (const auto& f : frames) out.push_back(f->text);
  return out;
}

TEST(WatchHub, AJoiningClientGetsTheVersionThenTheLatestKeptFrameOfEachKey) {
  WatchHub hub(R"({"class":"version"})");
  hub.publish(WatchClass::imu, R"({"class":"imu"})");  // nobody listening: published, sent to no one
  hub.publish_kept(KeptFor::daemon, "status imu", WatchClass::status, R"({"class":"status","device":"imu","state":"connecting"})");
  hub.publish_kept(KeptFor::daemon, "status gas", WatchClass::status, R"({"class":"status","device":"gas","state":"streaming"})");
  hub.publish_kept(KeptFor::daemon, "status imu", WatchClass::status, R"({"class":"status","device":"imu","state":"streaming"})");

  const std::vector<std::string> first = texts(hub.join(nullptr));
  ASSERT_EQ(first.size(), 3u);
  EXPECT_EQ(first[0], R"({"class":"version"})");
  EXPECT_EQ(first[1], R"({"class":"status","device":"imu","state":"streaming"})");
  EXPECT_EQ(first[2], R"({"class":"status","device":"gas","state":"streaming"})");
  EXPECT_EQ(hub.clients(), 1u);
  EXPECT_EQ(hub.counters().frames_published, 4u);
  EXPECT_EQ(hub.counters().clients_joined, 1u);

  hub.publish(WatchClass::imu, R"({"class":"imu"})");  // the joined session has expired: skipped, not an error
  hub.leave(nullptr);
  EXPECT_EQ(hub.clients(), 0u);
  EXPECT_EQ(hub.counters().frames_published, 5u);
}

TEST(WatchHub, ALateJoinerGetsWhereTheSessionStandsUntilTheNextSessionStarts) {
  WatchHub hub(R"({"class":"version"})");
  hub.publish_kept(KeptFor::daemon, "status imu", WatchClass::status, "imu streaming");
  hub.publish_kept(KeptFor::session, "session", WatchClass::session, "session 1 running");
  hub.publish_kept(KeptFor::session, "phase", WatchClass::phase, "ascending");
  hub.publish_kept(KeptFor::session, "cue", WatchClass::cue, "go down");
  hub.publish_kept(KeptFor::session, "zone", WatchClass::zone, "above");
  hub.publish_kept(KeptFor::session, "model vo2_ml_min", WatchClass::model, "vo2 snapshot 1");
  hub.publish_kept(KeptFor::session, "phase", WatchClass::phase, "descending");
  hub.publish_kept(KeptFor::session, "model vo2_ml_min", WatchClass::model, "vo2 snapshot 2");
  hub.publish(WatchClass::stride, "a stride");  // news of the moment: not kept

  std::vector<SharedFrame> first = hub.join(nullptr);
  EXPECT_EQ(texts(first), (std::vector<std::string>{"{\"class\":\"version\"}", "imu streaming", "session 1 running",
                                                    "descending", "go down", "above", "vo2 snapshot 2"}));
  EXPECT_EQ(first[3]->cls, WatchClass::phase);

  hub.forget(KeptFor::session);
  hub.publish_kept(KeptFor::session, "session", WatchClass::session, "session 2 running");
  EXPECT_EQ(texts(hub.join(nullptr)),
            (std::vector<std::string>{"{\"class\":\"version\"}", "imu streaming", "session 2 running"}));
}

}  // namespace
}  // namespace physiod::api
