// JSON forms of the gas driver's events and counters (see gas_json.h).
#include "daemon/gas_json.h"

#include "api/breath_json.h"

namespace physiod::daemon {

namespace {

using drivers::gas::GasEvent;

std::string_view event_name(GasEvent::Kind k) {
  switch (k) {
    case GasEvent::Kind::breath: return "breath";
    case GasEvent::Kind::state: return "state";
    case GasEvent::Kind::header: return "header";
    case GasEvent::Kind::dropped: return "dropped";
    case GasEvent::Kind::warning: return "warning";
  }
  return "?";
}

nlohmann::json status(std::string_view event, drivers::DeviceState state, const std::string& message) {
  return {{"class", "status"}, {"device", "gas"}, {"event", event}, {"state", drivers::to_string(state)},
          {"message", message}};
}

}  // namespace

nlohmann::json gas_event_json(const GasEvent& e, bool with_receive_time) {
  if (e.kind == GasEvent::Kind::breath) return api::breath_json(e.breath, with_receive_time);
  return status(event_name(e.kind), e.state, e.message);
}

nlohmann::json gas_counters_json(const drivers::gas::GasCounters& c, drivers::DeviceState state) {
  nlohmann::json j = status("counters", state, c.last_error);
  j["bytes"] = c.protocol.bytes;
  j["breaths"] = c.protocol.breaths;
  j["flagged_breaths"] = c.protocol.flagged_breaths;
  j["headers"] = c.protocol.headers;
  j["dropped_lines"] = c.protocol.dropped_lines;
  j["garbage_lines"] = c.protocol.garbage_lines;
  j["overlong_lines"] = c.protocol.overlong_lines;
  j["bytes_discarded"] = c.protocol.bytes_discarded;
  j["reconnects"] = c.reconnects;
  j["open_failures"] = c.open_failures;
  return j;
}

}  // namespace physiod::daemon
