// Answers to watch clients' messages (see watch_commands.h).
#include "api/watch_commands.h"

#include <nlohmann/json.hpp>

#include "api/json_text.h"

namespace physiod::api {
namespace {

std::string error_frame(std::string message) {
  return json_text(nlohmann::ordered_json{{"class", "error"}, {"message", std::move(message)}});
}

}  // namespace

std::string watch_reply(std::string_view message, bool text) {
  if (!text) return error_frame("a watch message is JSON text, not binary");
  const nlohmann::json j = nlohmann::json::parse(message, nullptr, false);
  if (j.is_discarded()) return error_frame("a watch message is a JSON object such as {\"class\":\"ping\"}: this is not JSON");
  if (!j.is_object() || !j.contains("class") || !j["class"].is_string())
    return error_frame("a watch message is a JSON object with a \"class\" (known: ping)");
  const std::string& cls = j["class"].get_ref<const std::string&>();
  if (cls != "ping") return error_frame("unknown watch message class " + cls + " (known: ping)");
  nlohmann::ordered_json pong{{"class", "pong"}};
  if (j.contains("id")) pong["id"] = j["id"];
  return json_text(pong);
}

}  // namespace physiod::api
