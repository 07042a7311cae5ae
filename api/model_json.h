// The "Fitted model JSON" of DESIGN.md (REST export and `physio fit --json`): a FirModel
// and the names of its channels <-> JSON, and the words the JSON shares with physio's
// options (kernel tc|ss|dc|di, tuning ml|gcv|sure|grid|fixed, noise ls|joint, offset
// baseline|constant, prewindow hold|zero, status ok|warning|failed).
//
// Besides the contract's members, the JSON carries what a reader needs to reproduce a
// prediction or the fit: "offset", "prewindow", "baseline_samples", "noise", "dof",
// "status", "message", and for an automatic kernel choice the "candidates".
// The software string ("physiod x.y.z") is passed in: api/ does not see daemon/.
// Reading validates every member it uses and names the first one that is missing, of
// the wrong type, out of its domain, or of a length inconsistent with "order".
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "model/identification/fir.h"

namespace physiod::api {

struct ModelChannels {
  std::string input;   // session CSV column of the input, e.g. "phase"
  std::string output;  // e.g. "vo2_ml_min"
};

// Members in the contract's order (an ordered_json converts to nlohmann::json implicitly).
nlohmann::ordered_json model_to_json(const identification::FirModel& m, const ModelChannels& channels,
                                     std::string_view software);

enum class ModelJsonStatus { ok, syntax_error, invalid };

struct ModelJson {
  ModelJsonStatus status = ModelJsonStatus::ok;
  std::string message;  // "member 'impulse_response': 399 values, 'order' is 400"
  identification::FirModel model;
  ModelChannels channels;
  std::string software;
};

ModelJson model_from_json(const nlohmann::json& j);
ModelJson parse_model_json(std::string_view text);  // syntax errors reported, never thrown

// The shared vocabulary.
std::string_view tuning_name(identification::Tuning t);
std::optional<identification::Tuning> parse_tuning(std::string_view s);
std::string_view noise_name(identification::NoiseMode m);
std::optional<identification::NoiseMode> parse_noise(std::string_view s);
std::string_view offset_name(identification::OffsetMode m);
std::optional<identification::OffsetMode> parse_offset(std::string_view s);
std::string_view prewindow_name(identification::Prewindow p);
std::optional<identification::Prewindow> parse_prewindow(std::string_view s);
std::string_view status_name(identification::FitStatus s);
std::optional<identification::FitStatus> parse_status(std::string_view s);
std::string_view factor_name(identification::FactorStatus s);
std::optional<identification::FactorStatus> parse_factor(std::string_view s);

}  // namespace physiod::api
