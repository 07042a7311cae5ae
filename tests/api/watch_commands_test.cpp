// The watch's answers to what a client sends (api/watch_commands.h).
#include "api/watch_commands.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace physiod::api {
namespace {

nlohmann::json reply(std::string_view message, bool text = true) {
  WatchSelection selection;
  const WatchFrame frame = watch_reply(message, text, selection);
  const nlohmann::json j = nlohmann::json::parse(frame.text);
  EXPECT_EQ(j["class"], to_string(frame.cls));
  return j;
}

TEST(WatchCommands, APingIsAnsweredWithItsId) {
  EXPECT_EQ(reply(R"({"class":"ping","id":42})"), nlohmann::json::parse(R"({"class":"pong","id":42})"));
  EXPECT_EQ(reply(R"({"class":"ping","id":{"sent_ms":1.5}})")["id"]["sent_ms"], 1.5);
  EXPECT_EQ(reply(R"({"class":"ping"})"), nlohmann::json::parse(R"({"class":"pong"})"));
}

TEST(WatchCommands, AnythingElseIsAnErrorFrameNamingWhatIsWrong) {
  for (const auto& [message, text, needle] : std::vector<std::tuple<std::string, bool, std::string>>{
           {"hello", true, "not JSON"},
           {"", true, "not JSON"},
           {"[1,2]", true, "with a \"class\""},
           {R"({"class":7})", true, "with a \"class\""},
           {R"({"class":"poll"})", true, "unknown watch message class poll"},
           {R"({"class":"ping"})", false, "not binary"},
           {"{\"class\":\"\xff\"}", true, "not JSON"},
       }) {
    SCOPED_TRACE(message);
    const nlohmann::json r = reply(message, text);
    EXPECT_EQ(r["class"], "error");
    EXPECT_NE(r["message"].get<std::string>().find(needle), std::string::npos) << r.dump();
  }
}

TEST(WatchCommands, AWatchMessageSwitchesClassesAndIsAnsweredWithTheSettingsInForce) {
  WatchSelection selection;
  for (std::size_t i = 0; i < kWatchClasses; ++i) EXPECT_TRUE(selection.wants(static_cast<WatchClass>(i)));

  WatchFrame r = watch_reply(R"({"class":"watch","imu":false,"stride":false,"model":true})", true, selection);
  ASSERT_EQ(r.cls, WatchClass::watch);
  nlohmann::json j = nlohmann::json::parse(r.text);
  EXPECT_EQ(j["imu"], false);
  EXPECT_EQ(j["stride"], false);
  EXPECT_EQ(j["model"], true);
  EXPECT_EQ(j["breath"], true);
  EXPECT_EQ(j.size(), kSelectableClasses + 1);  // every selectable class, and "class"
  EXPECT_FALSE(selection.wants(WatchClass::imu));
  EXPECT_FALSE(selection.wants(WatchClass::stride));
  EXPECT_TRUE(selection.wants(WatchClass::phase));

  // A bad member changes nothing, not even the good members before it.
  for (const auto& [message, needle] : std::vector<std::pair<std::string, std::string>>{
           {R"({"class":"watch","phase":false,"imu":1})", "imu must be true or false"},
           {R"({"class":"watch","phase":false,"gps":true})", "gps is not one of them"},
           {R"({"class":"watch","phase":false,"error":false})", "error is not one of them"},
       }) {
    SCOPED_TRACE(message);
    r = watch_reply(message, true, selection);
    EXPECT_EQ(r.cls, WatchClass::error);
    EXPECT_NE(r.text.find(needle), std::string::npos) << r.text;
    EXPECT_TRUE(selection.wants(WatchClass::phase));
    EXPECT_FALSE(selection.wants(WatchClass::imu));
  }

  // Asking alone changes nothing; switching on again works; the answers always go.
  r = watch_reply(R"({"class":"watch"})", true, selection);
  EXPECT_EQ(nlohmann::json::parse(r.text)["imu"], false);
  watch_reply(R"({"class":"watch","imu":true})", true, selection);
  EXPECT_TRUE(selection.wants(WatchClass::imu));
  for (WatchClass c : {WatchClass::version, WatchClass::error, WatchClass::pong, WatchClass::watch}) {
    selection.set(c, false);
    EXPECT_TRUE(selection.wants(c));
  }
}

TEST(WatchFrame, EveryClassNameReadsBackAsItsClass) {
  for (std::size_t i = 0; i < kWatchClasses; ++i) {
    const auto c = static_cast<WatchClass>(i);
    EXPECT_EQ(watch_class_of(to_string(c)), c);
  }
  EXPECT_EQ(watch_class_of("gps"), std::nullopt);
}

}  // namespace
}  // namespace physiod::api
