// JSON form of a breath record: the "breath" class of the WebSocket frames and of
// `physio gas-read` (DESIGN.md: WebSocket frames; names with their units).
#pragma once

#include <nlohmann/json.hpp>

#include "model/signal/breath_record.h"

namespace physiod::api {

// {"class":"breath","t_s":..,"vo2_ml_min":..,...,"flags":[..]}; absent channels are left
// out, flags only when there are any. with_receive_time adds "received_s" (the host's
// monotonic clock, s): off for recorded-stream comparisons, which must not depend on it.
nlohmann::json breath_json(const signal::BreathRecord& b, bool with_receive_time);

// The watch's frame of a breath in a session: "t_s" is its receive time on the session
// clock (DESIGN.md: every t_s on one monotonic clock), "analyser_t_s" the analyser's own
// time (b.t_s), then the channels and flags as above.
nlohmann::json breath_frame_json(const signal::BreathRecord& b, double t_s);

}  // namespace physiod::api
