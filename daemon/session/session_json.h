// JSON payloads of the session's own events: the watch's "session" frame and the stored
// "session" event, one form for both.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace physiod::daemon::session {

// {"class":"session","id":..,"state":..,"t_s":..}
inline nlohmann::ordered_json session_json(std::int64_t session_id, const std::string& state, double t_s) {
  return {{"class", "session"}, {"id", session_id}, {"state", state}, {"t_s", t_s}};
}

}  // namespace physiod::daemon::session
