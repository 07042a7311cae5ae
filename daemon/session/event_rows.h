// A stage's result as the store keeps it (the events table; a live model in the
// model_snapshots table): its class, its time on
// the session clock (s) and its JSON payload. One mapping for the store (store_sink.h)
// and for a replay's comparison (replay.h), so that a replay's rows equal the stored
// ones byte for byte exactly when the stages computed the same numbers (the payloads
// print doubles in their shortest round-trip form).
#pragma once

#include <string>

#include "daemon/session/live_identification.h"
#include "model/phase/phase_detector.h"
#include "model/protocol/controller.h"

namespace physiod::daemon::session {

struct EventRow {
  double t_s = 0.0;
  std::string event_class;  // "stride", "phase", "cue"; "model" for a live model snapshot
  std::string payload_json;

  friend bool operator==(const EventRow&, const EventRow&) = default;
};

EventRow event_row(const phase::StrideEvent& stride);
EventRow event_row(const phase::PhaseChange& change);
EventRow event_row(const protocol::ProtocolEvent& event);
// A snapshot's row of the model_snapshots table (its payload: live_model_json.h).
EventRow event_row(const LiveSnapshot& snapshot);
// A coach's marker: class "marker", payload {"text": TEXT}.
inline constexpr const char* kMarkerClass = "marker";
EventRow event_row_of_marker(double t_s, const std::string& text);

}  // namespace physiod::daemon::session
