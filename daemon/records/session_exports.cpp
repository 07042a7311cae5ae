// A stored session's downloads (see session_exports.h).
#include "daemon/records/session_exports.h"

#include <map>
#include <stdexcept>

#include "api/json_text.h"
#include "db/session_reader.h"
#include "db/session_store.h"
#include "model/common/exercise_phase.h"
#include "model/signal/session_csv.h"

namespace physiod::daemon::records {
namespace {

constexpr const char* kFlagSeparator = ";";  // a flag is one word (driver's names)

api::ExportReply refused(api::Outcome o, std::string message) {
  api::ExportReply r;
  r.outcome = o;
  r.message = std::move(message);
  return r;
}

// Appends (t, v) to a channel, a later value at the same time replacing the earlier one
// (two stored phase changes in one ms: the later holds).
template <class Channel, class V>
void put(Channel& c, double t, V v) {
  if (!c.t_s.empty() && c.t_s.back() >= t) {
    if (c.t_s.back() > t) return;  // rows are read in seq order, which is time order per class
    c.value.back() = std::move(v);
    return;
  }
  c.t_s.push_back(t);
  c.value.push_back(std::move(v));
}

std::string breaths_csv(const db::Database& db, std::int64_t id, std::string& error) {
  using signal::Channel;
  using signal::TextChannel;
  enum Column { phase, vo2, vco2, hr, rf, vt, ve, rer, feo2, feco2, analyser_t, kColumns };
  static constexpr const char* kNames[kColumns] = {"phase",  "vo2_ml_min", "vco2_ml_min", "hr_bpm",
                                                   "rf_bpm", "vt_l",       "ve_l_min",    "rer",
                                                   "feo2_pct", "feco2_pct", "analyser_t_s"};
  std::vector<Channel> numbers;
  for (const char* n : kNames) numbers.push_back(Channel{n, {}});
  std::vector<TextChannel> texts{{"phase_name", {}, {}}, {"verdict", {}, {}}, {"flags", {}, {}}};
  int code = identification_input(ExercisePhase::rest, 0);
  put(numbers[phase].series, 0.0, static_cast<double>(code));
  put(texts[0], 0.0, std::string(to_string(ExercisePhase::rest)));
  db::for_each_event(db, id, [&](const db::StoredEvent& e) {
    if (e.event_class != "phase") return;
    const nlohmann::json p = nlohmann::json::parse(e.payload_json, nullptr, false);
    if (!p.is_object() || !p.contains("phase") || !p["phase"].is_string()) return;
    const std::optional<ExercisePhase> to = parse_exercise_phase(p["phase"].get<std::string>());
    if (!to) return;
    code = identification_input(*to, code);
    put(numbers[phase].series, e.t_s, static_cast<double>(code));
    put(texts[0], e.t_s, std::string(to_string(*to)));
  });
  db::for_each_breath(db, id, [&](const db::StoredBreath& b) {
    const std::pair<Column, const std::optional<double>*> values[] = {
        {vo2, &b.vo2_ml_min}, {vco2, &b.vco2_ml_min}, {hr, &b.hr_bpm},     {rf, &b.rf_bpm},
        {vt, &b.vt_l},        {ve, &b.ve_l_min},      {rer, &b.rer},       {feo2, &b.feo2_pct},
        {feco2, &b.feco2_pct}, {analyser_t, &b.analyser_t_s}};
    for (const auto& [column, v] : values)
      if (*v) put(numbers[column].series, b.t_s, **v);
    put(texts[1], b.t_s, std::string(db::to_text(b.verdict)));
    std::string flags;
    for (const std::string& f : b.flags) flags += (flags.empty() ? "" : kFlagSeparator) + f;
    if (!flags.empty()) put(texts[2], b.t_s, flags);
  });
  const signal::CsvText text = signal::format_session_csv(numbers, texts);
  if (text.status != signal::CsvStatus::ok) error = text.message;
  return text.text;
}

std::string events_json(const db::Database& db, std::int64_t id, const std::string& state) {
  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  db::for_each_event(db, id, [&](const db::StoredEvent& e) {
    events.push_back(event_json(e.seq, e.t_s, e.event_class, e.payload_json));
  });
  nlohmann::ordered_json doc{{"session_id", id}, {"state", state}};
  doc["events"] = std::move(events);
  return api::json_text(doc);
}

// The end-of-session models and the latest live snapshot of each output.
struct StoredModels {
  std::vector<db::StoredModel> models;
  std::map<db::ModelOutput, db::StoredSnapshot> latest;
};

StoredModels stored_models(const db::Database& db, std::int64_t id) {
  StoredModels m;
  db::for_each_model(db, id, [&](const db::StoredModel& x) { m.models.push_back(x); });
  for (db::ModelOutput output : {db::ModelOutput::vo2, db::ModelOutput::vco2})
    if (std::optional<db::StoredSnapshot> s = db::read_latest_snapshot(db, id, output)) m.latest.emplace(output, *s);
  return m;
}

nlohmann::ordered_json parsed(const std::string& json) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(json, nullptr, false);
  return j.is_discarded() ? nlohmann::ordered_json(json) : j;
}

std::string models_json(const db::Database& db, std::int64_t id, const std::string& state) {
  const StoredModels m = stored_models(db, id);
  nlohmann::ordered_json models = nlohmann::ordered_json::array(), live = nlohmann::ordered_json::array();
  for (const db::StoredModel& x : m.models) {
    nlohmann::ordered_json j{{"seq", x.seq}, {"output", db::to_text(x.output)}, {"kind", x.kind}};
    j["model"] = parsed(x.json);
    j["options"] = parsed(x.options_json);
    models.push_back(std::move(j));
  }
  for (const auto& [output, s] : m.latest) {
    nlohmann::ordered_json j{{"seq", s.seq}, {"t_s", s.t_s}};
    const nlohmann::ordered_json payload = parsed(s.json);
    for (const char* k : {"output", "state", "counters", "model"})
      if (payload.is_object() && payload.contains(k)) j[k] = payload[k];
    live.push_back(std::move(j));
  }
  nlohmann::ordered_json doc{{"session_id", id}, {"state", state}};
  doc["models"] = std::move(models);
  doc["live"] = std::move(live);
  return api::json_text(doc);
}

// The output's model JSON: the whole-session one, else the latest live one; "" if none.
std::string model_of(const db::Database& db, std::int64_t id, db::ModelOutput output) {
  const StoredModels m = stored_models(db, id);
  for (const db::StoredModel& x : m.models)
    if (x.output == output && x.kind == db::kWholeSessionModel) return x.json;
  if (const auto it = m.latest.find(output); it != m.latest.end()) {
    const nlohmann::ordered_json payload = parsed(it->second.json);
    if (payload.is_object() && payload.contains("model")) return api::json_text(payload["model"]);
  }
  return "";
}

}  // namespace

nlohmann::ordered_json breath_json(const db::StoredBreath& b) {
  const auto opt = [](const std::optional<double>& v) { return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr); };
  return {{"seq", b.seq},
          {"t_s", b.t_s},
          {"analyser_t_s", opt(b.analyser_t_s)},
          {"vo2_ml_min", opt(b.vo2_ml_min)},
          {"vco2_ml_min", opt(b.vco2_ml_min)},
          {"hr_bpm", opt(b.hr_bpm)},
          {"rf_bpm", opt(b.rf_bpm)},
          {"vt_l", opt(b.vt_l)},
          {"ve_l_min", opt(b.ve_l_min)},
          {"rer", opt(b.rer)},
          {"feo2_pct", opt(b.feo2_pct)},
          {"feco2_pct", opt(b.feco2_pct)},
          {"flags", b.flags},
          {"verdict", db::to_text(b.verdict)}};
}

nlohmann::ordered_json event_json(std::int64_t seq, double t_s, const std::string& event_class,
                                  const std::string& payload_json) {
  nlohmann::ordered_json e{{"seq", seq}, {"t_s", t_s}, {"class", event_class}};
  // A stored payload is JSON by construction; one that is not is carried as its text.
  const nlohmann::ordered_json payload = nlohmann::ordered_json::parse(payload_json, nullptr, false);
  e["payload"] = payload.is_discarded() ? nlohmann::ordered_json(payload_json) : payload;
  return e;
}

api::ExportReply export_session(const db::Database& db, std::int64_t id, api::SessionExport what) {
  const std::optional<db::StoredSession> s = db::find_session(db, id);
  if (!s) return refused(api::Outcome::not_found, "no session " + std::to_string(id));
  api::ExportReply r;
  r.session_state = db::to_text(s->state);
  const std::string stem = "session-" + std::to_string(id);
  switch (what) {
    case api::SessionExport::breaths_csv: {
      std::string error;
      r.body = breaths_csv(db, id, error);
      // The store's rows are finite numbers in time order per class: a refusal is a bug.
      if (!error.empty()) throw std::logic_error("session " + std::to_string(id) + " breaths.csv: " + error);
      r.content_type = "text/csv; charset=utf-8";
      r.filename = stem + "-breaths.csv";
      break;
    }
    case api::SessionExport::session_csv: {
      const std::optional<db::StoredGrid> g = db::read_grid(db, id);
      if (!g) {
        if (s->state == db::SessionState::running || s->state == db::SessionState::recovering)
          return refused(api::Outcome::conflict, "session " + std::to_string(id) + " is " + *r.session_state +
                                                     ": its identification grid is stored at its end");
        return refused(api::Outcome::not_found,
                       "session " + std::to_string(id) + " has no identification grid (" + *r.session_state +
                           (s->state == db::SessionState::interrupted ? ": it never reached its end" : "") + ")");
      }
      r.body = g->csv;
      r.content_type = "text/csv; charset=utf-8";
      r.filename = stem + ".csv";
      break;
    }
    case api::SessionExport::events:
      r.body = events_json(db, id, *r.session_state);
      r.content_type = "application/json";
      r.filename = stem + "-events.json";
      break;
    case api::SessionExport::models:
      r.body = models_json(db, id, *r.session_state);
      r.content_type = "application/json";
      r.filename = stem + "-models.json";
      break;
    case api::SessionExport::vo2_model:
    case api::SessionExport::vco2_model: {
      const db::ModelOutput output =
          what == api::SessionExport::vo2_model ? db::ModelOutput::vo2 : db::ModelOutput::vco2;
      r.body = model_of(db, id, output);
      if (r.body.empty())
        return refused(api::Outcome::not_found, "session " + std::to_string(id) + " has no " + db::to_text(output) +
                                                    " model yet (the live model starts after its warm-up)");
      r.content_type = "application/json";
      r.filename = stem + "-" + db::to_text(output) + "-model.json";
      break;
    }
  }
  return r;
}

}  // namespace physiod::daemon::records
