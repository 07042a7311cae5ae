// JSON forms of the gas driver's events and counters: the lines of `physio gas-read` and
// the "breath" / "status" WebSocket frames (DESIGN.md), in one place.
#pragma once

#include <nlohmann/json.hpp>

#include "drivers/gas/gas_reader.h"

namespace physiod::daemon {

// A breath: api::breath_json; anything else: {"class":"status","device":"gas",
// "event":"state"|"header"|"dropped"|"warning","state":..,"message":..}.
nlohmann::json gas_event_json(const drivers::gas::GasEvent& e, bool with_receive_time);

// {"class":"status","device":"gas","event":"counters","state":..,"bytes":..,...}
nlohmann::json gas_counters_json(const drivers::gas::GasCounters& c, drivers::DeviceState state);

}  // namespace physiod::daemon
