// Answers to watch clients' messages (see watch_commands.h).
#include "api/watch_commands.h"

#include <nlohmann/json.hpp>

#include "api/json_text.h"

namespace physiod::api {
namespace {

constexpr std::string_view kKnown = " (known: ping, watch)";

WatchFrame error_frame(std::string message) {
  return {WatchClass::error,
          json_text(nlohmann::ordered_json{{"class", to_string(WatchClass::error)}, {"message", std::move(message)}})};
}

WatchFrame pong(const nlohmann::json& j) {
  nlohmann::ordered_json pong{{"class", to_string(WatchClass::pong)}};
  if (j.contains("id")) pong["id"] = j["id"];
  return {WatchClass::pong, json_text(pong)};
}

WatchFrame watch(const nlohmann::json& j, WatchSelection& selection) {
  WatchSelection next = selection;
  for (const auto& [name, value] : j.items()) {
    if (name == "class") continue;
    const std::optional<WatchClass> c = watch_class_of(name);
    if (!c || !selectable(*c))
      return error_frame("a watch message names frame classes to switch on or off; " + name +
                         " is not one of them (imu, stride, phase, breath, cue, zone, model, session, "
                         "marker, calibration, status); nothing was changed");
    if (!value.is_boolean())
      return error_frame("watch member " + name + " must be true or false; nothing was changed");
    next.set(*c, value.get<bool>());
  }
  selection = next;
  return {WatchClass::watch, json_text(selection.to_json())};
}

}  // namespace

WatchFrame watch_reply(std::string_view message, bool text, WatchSelection& selection) {
  if (!text) return error_frame("a watch message is JSON text, not binary");
  const nlohmann::json j = nlohmann::json::parse(message, nullptr, false);
  if (j.is_discarded()) return error_frame("a watch message is a JSON object such as {\"class\":\"ping\"}: this is not JSON");
  if (!j.is_object() || !j.contains("class") || !j["class"].is_string())
    return error_frame("a watch message is a JSON object with a \"class\"" + std::string(kKnown));
  const std::string& cls = j["class"].get_ref<const std::string&>();
  if (cls == "ping") return pong(j);
  if (cls == "watch") return watch(j, selection);
  return error_frame("unknown watch message class " + cls + std::string(kKnown));
}

}  // namespace physiod::api
