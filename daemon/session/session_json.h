// JSON payloads of the session's own events: the watch's "session" frame and the stored
// "session" event, one form for both.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "daemon/session/pipeline_sink.h"

namespace physiod::daemon::session {

// {"class":"session","id":..,"state":..,"t_s":..}
inline nlohmann::ordered_json session_json(std::int64_t session_id, const std::string& state, double t_s) {
  return {{"class", "session"}, {"id", session_id}, {"state", state}, {"t_s", t_s}};
}

// A resumed session's frame and event: its state goes on, with the time it went without.
inline nlohmann::ordered_json resumed_session_json(const ResumedSession& r) {
  nlohmann::ordered_json j = session_json(r.session_id, r.recovering ? "recovering" : "running", r.t_s);
  j["resumed"] = true;
  j["gap_s"] = r.gap_s;
  return j;
}

}  // namespace physiod::daemon::session
