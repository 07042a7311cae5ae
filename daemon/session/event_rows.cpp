// Stage results as stored event rows (see event_rows.h).
#include "daemon/session/event_rows.h"

#include "api/json_text.h"
#include "daemon/imu_json.h"
#include "daemon/session/live_model_json.h"
#include "daemon/session/protocol_json.h"

namespace physiod::daemon::session {

EventRow event_row(const phase::StrideEvent& s) { return {s.t_end_s, "stride", api::json_text(stride_json(s))}; }

EventRow event_row(const phase::PhaseChange& c) {
  return {c.t_s, "phase", api::json_text(phase_change_json(c.t_s, c.t_start_s, c.from, c.to, c.confidence))};
}

EventRow event_row(const protocol::ProtocolEvent& e) { return {e.t_s, "cue", api::json_text(protocol_event_json(e))}; }

EventRow event_row(const LiveSnapshot& s) { return {s.t_s, "model", api::json_text(live_model_json(s))}; }

EventRow event_row_of_marker(double t_s, const std::string& text) {
  nlohmann::ordered_json payload;
  payload["text"] = text;
  return {t_s, kMarkerClass, api::json_text(payload)};
}

}  // namespace physiod::daemon::session
