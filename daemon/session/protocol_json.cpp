// JSON of the protocol stage's results (see protocol_json.h).
#include "daemon/session/protocol_json.h"

#include <cmath>

namespace physiod::daemon::session {
namespace {

using json = nlohmann::ordered_json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

json protocol_event_json(const protocol::ProtocolEvent& e) {
  return {{"class", "cue"},
          {"event", protocol::to_string(e.kind)},
          {"cue", e.cue == protocol::Cue::none ? json(nullptr) : json(protocol::to_string(e.cue))},
          {"t_s", e.t_s},
          {"reason", e.reason},
          {"phase", to_string(e.phase)},
          {"hr_bpm", number_or_null(e.hr_bpm)},
          {"threshold_bpm", number_or_null(e.threshold_bpm)},
          {"ref_t_s", number_or_null(e.ref_t_s)},
          {"duration_s", number_or_null(e.duration_s)},
          {"periods", e.periods}};
}

std::string_view zone_name(const ZoneReport& z) {
  if (!std::isfinite(z.hr_bpm)) return {};
  if (z.hr_bpm >= z.stop_bpm) return "stop";
  if (z.hr_bpm > z.upper_bpm) return "above";
  if (z.hr_bpm < z.lower_bpm) return "below";
  return "in";
}

json zone_json(const ZoneReport& z) {
  const std::string_view zone = zone_name(z);
  return {{"class", "zone"},
          {"t_s", z.t_s},
          {"hr_bpm", number_or_null(z.hr_bpm)},
          {"hr_fraction_max", number_or_null(z.hr_bpm / z.hr_max_bpm)},
          {"zone", zone.empty() ? json(nullptr) : json(zone)},
          {"hr_max_bpm", z.hr_max_bpm},
          {"lower_bpm", z.lower_bpm},
          {"upper_bpm", z.upper_bpm},
          {"stop_bpm", z.stop_bpm},
          {"hr_status", protocol::to_string(z.hr_status)},
          {"phase", to_string(z.phase)},
          {"cue", z.outstanding == protocol::Cue::none ? json(nullptr) : json(protocol::to_string(z.outstanding))},
          {"stop_standing", z.stop_standing},
          {"periods", z.periods}};
}

}  // namespace physiod::daemon::session
