// The watch's answers to what a client sends (api/watch_commands.h).
#include "api/watch_commands.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace physiod::api {
namespace {

nlohmann::json reply(std::string_view message, bool text = true) {
  return nlohmann::json::parse(watch_reply(message, text));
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
           {R"({"class":"watch","enable":true})", true, "unknown watch message class watch"},
           {R"({"class":"ping"})", false, "not binary"},
           {"{\"class\":\"\xff\"}", true, "not JSON"},
       }) {
    SCOPED_TRACE(message);
    const nlohmann::json r = reply(message, text);
    EXPECT_EQ(r["class"], "error");
    EXPECT_NE(r["message"].get<std::string>().find(needle), std::string::npos) << r.dump();
  }
}

}  // namespace
}  // namespace physiod::api
