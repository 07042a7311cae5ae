// JSON form of a breath record (see breath_json.h).
#include "api/breath_json.h"

namespace physiod::api {

namespace {

void add_channels(const signal::BreathRecord& b, nlohmann::json& j) {
  const std::pair<const char*, const std::optional<double>*> channels[] = {
      {"vo2_ml_min", &b.vo2_ml_min}, {"vco2_ml_min", &b.vco2_ml_min}, {"hr_bpm", &b.hr_bpm},
      {"rf_bpm", &b.rf_bpm},         {"vt_l", &b.vt_l},               {"ve_l_min", &b.ve_l_min},
      {"feo2_pct", &b.feo2_pct},     {"feco2_pct", &b.feco2_pct},     {"rer", &b.rer},
  };
  for (const auto& [name, value] : channels)
    if (*value) j[name] = **value;
  if (!b.flags.empty()) j["flags"] = b.flags;
}

}  // namespace

nlohmann::json breath_json(const signal::BreathRecord& b, bool with_receive_time) {
  nlohmann::json j = nlohmann::json::object();
  j["class"] = "breath";
  j["t_s"] = b.t_s;
  add_channels(b, j);
  if (with_receive_time) j["received_s"] = static_cast<double>(b.received_ns) * 1e-9;
  return j;
}

nlohmann::json breath_frame_json(const signal::BreathRecord& b, double t_s) {
  nlohmann::json j = nlohmann::json::object();
  j["class"] = "breath";
  j["t_s"] = t_s;
  j["analyser_t_s"] = b.t_s;
  add_channels(b, j);
  return j;
}

}  // namespace physiod::api
