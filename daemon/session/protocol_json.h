// JSON of the protocol stage's results, one form for the watch and the store: the "cue"
// frame / stored event (every protocol controller event: a cue, cue followed or not, stop
// cleared, HR lost or recovered, a period completed, the session's start and end) and
// the watch's "zone" frame (the heart rate against the zone after a breath). Times in s
// on the session clock, heart rates in bpm; a value the controller has not (NaN) is null.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "daemon/session/pipeline_sink.h"

namespace physiod::daemon::session {

// {"class":"cue","event":"cue","cue":"go_down","t_s":..,"reason":..,"phase":..,"hr_bpm":..,
//  "threshold_bpm":..,"ref_t_s":..,"duration_s":..,"periods":..}
nlohmann::ordered_json protocol_event_json(const protocol::ProtocolEvent& e);

// Where a smoothed HR lies (METHOD.md section 4): "below" the lower threshold, "in" the
// zone, "above" the upper one, "stop" at or above the safety ceiling; empty when no HR.
std::string_view zone_name(const ZoneReport& z);

// {"class":"zone","t_s":..,"hr_bpm":..,"hr_fraction_max":..,"zone":..,"hr_max_bpm":..,
//  "lower_bpm":..,"upper_bpm":..,"stop_bpm":..,"hr_status":..,"phase":..,"cue":..,
//  "stop_standing":..,"periods":..}
nlohmann::ordered_json zone_json(const ZoneReport& z);

}  // namespace physiod::daemon::session
