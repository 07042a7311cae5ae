// JSON of the live identification's results (see live_model_json.h).
#include "daemon/session/live_model_json.h"

#include "api/model_json.h"

namespace physiod::daemon::session {
namespace {

using json = nlohmann::ordered_json;

json judgement_json(const std::optional<signal::BreathJudgement>& j) {
  if (!j) return nullptr;
  json out{{"verdict", signal::to_string(j->verdict)}};
  if (j->verdict == signal::BreathVerdict::accepted || j->verdict == signal::BreathVerdict::outlier) {
    out["lo"] = j->lo;
    out["hi"] = j->hi;
  }
  if (!j->reason.empty()) out["reason"] = j->reason;
  return out;
}

}  // namespace

json live_model_json(const LiveSnapshot& s) {
  return {{"class", "model"},
          {"output", s.column},
          {"t_s", s.t_s},
          {"state", identification::to_string(s.state)},
          {"counters",
           {{"samples_used", s.counters.samples_used},
            {"steps", s.counters.steps},
            {"steps_accepted", s.counters.steps_accepted}}},
          {"model", api::model_to_json(s.model, api::ModelChannels{"phase", s.column}, s.software)}};
}

json final_model_json(const FinalModel& m) {
  return api::model_to_json(m.model, api::ModelChannels{"phase", m.column}, m.software);
}

json final_options_json(const FinalModel& m) {
  return {{"input", "phase"},
          {"output", m.column},
          {"kernel", identification::to_string(m.options.kernel)},
          {"order", m.options.order},
          {"baseline_samples", m.options.baseline_samples},
          {"offset", api::offset_name(m.options.offset)},
          {"prewindow", api::prewindow_name(m.options.prewindow)},
          {"tune", api::tuning_name(m.options.tune.tuning)},
          {"noise", api::noise_name(m.options.tune.noise)}};
}

json cleaning_json(const BreathCleaning& c) { return {{"vo2", judgement_json(c.vo2)}, {"vco2", judgement_json(c.vco2)}}; }

}  // namespace physiod::daemon::session
