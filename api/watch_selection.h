// Which frame classes one watch client takes (gpsd's ?WATCH, DESIGN.md "WebSocket
// frames"): every class at first; a client's {"class":"watch", "imu": false, ...}
// (watch_commands.h) switches classes off or on again. A phone showing a session does not
// need the 10-Hz "imu" frames. The classes that answer the client (version, error, pong,
// watch) always go. Owned by one connection, on its executor: not thread-safe.
#pragma once

#include <bitset>
#include <nlohmann/json.hpp>

#include "api/watch_frame.h"

namespace physiod::api {

class WatchSelection {
 public:
  bool wants(WatchClass c) const { return !selectable(c) || !off_.test(index(c)); }
  void set(WatchClass c, bool on) {
    if (selectable(c)) off_.set(index(c), !on);
  }
  // {"class":"watch", "imu": true, ...}: every selectable class with its setting, the
  // answer to a "watch" message (the settings in force, as gpsd answers ?WATCH).
  nlohmann::ordered_json to_json() const;

 private:
  static std::size_t index(WatchClass c) { return static_cast<std::size_t>(c); }
  std::bitset<kSelectableClasses> off_;
};

}  // namespace physiod::api
