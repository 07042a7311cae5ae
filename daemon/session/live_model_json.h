// JSON of the live identification's results, one form for the watch and the store: the
// "model" frame / stored snapshot (an output's estimate in the fitted-model JSON of
// DESIGN.md, with the estimator's state), and a breath's cleaning verdicts (beside the
// "breath" frame's values).
#pragma once

#include <nlohmann/json.hpp>

#include "daemon/session/live_identification.h"

namespace physiod::daemon::session {

// {"class":"model","output":"vo2_ml_min","t_s":..,"state":"tracking",
//  "counters":{"samples_used":..,"steps":..,"steps_accepted":..},"model":{...DESIGN.md...}}
nlohmann::ordered_json live_model_json(const LiveSnapshot& s);

// A whole-session model: the fitted-model JSON of DESIGN.md (what `physio fit --json`
// writes for the same options), and those options as physio fit's own names
// ({"input":"phase","output":..,"kernel":"ss","order":150,"baseline_samples":60,
// "offset":"baseline","prewindow":"hold","tune":"ml","noise":"ls"}).
nlohmann::ordered_json final_model_json(const FinalModel& m);
nlohmann::ordered_json final_options_json(const FinalModel& m);

// {"vo2":{"verdict":"accepted","lo":..,"hi":..},"vco2":...}; an output without a value: null.
nlohmann::ordered_json cleaning_json(const BreathCleaning& c);

}  // namespace physiod::daemon::session
