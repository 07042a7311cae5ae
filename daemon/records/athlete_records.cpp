// Athletes over the store (see athlete_records.h).
#include "daemon/records/athlete_records.h"

#include <chrono>

#include "api/athlete_json.h"
#include "api/json_text.h"
#include "api/session_json.h"
#include "daemon/records/session_exports.h"
#include "db/session_reader.h"
#include "db/session_store.h"
#include "model/text/utc_time.h"

namespace physiod::daemon::records {
namespace {

api::AthleteView view_of(const db::StoredAthlete& a, std::vector<std::int64_t> sessions) {
  api::AthleteView v;
  v.id = a.id;
  v.fields.name = a.athlete.name;
  v.fields.birth_year = a.athlete.birth_year;
  v.fields.age_years = a.athlete.age_years;
  v.fields.mass_kg = a.athlete.mass_kg;
  v.fields.hr_max_bpm = a.athlete.hr_max_bpm;
  v.fields.notes = a.athlete.notes;
  v.hr_max_source = a.athlete.hr_max_source ? db::to_text(*a.athlete.hr_max_source) : "";
  v.created_utc = a.created_utc;
  v.sessions = std::move(sessions);
  return v;
}

std::string no_athlete(std::int64_t id) { return "no athlete " + std::to_string(id); }

}  // namespace

db::NewAthlete new_athlete(const api::AthleteFields& f) {
  db::NewAthlete a;
  a.name = f.name;
  a.age_years = f.age_years;
  a.mass_kg = f.mass_kg;
  a.birth_year = f.birth_year;
  a.notes = f.notes;
  if (f.hr_max_bpm) {
    a.hr_max_bpm = f.hr_max_bpm;
    a.hr_max_source = db::HrMaxSource::measured;
  }
  return a;
}

AthleteRecords::AthleteRecords(db::Database& database, SessionView session_view)
    : database_(database), session_view_(std::move(session_view)) {}

std::optional<api::AthleteView> AthleteRecords::view(std::int64_t id) const {
  const std::optional<db::StoredAthlete> a = db::find_athlete(database_, id);
  if (!a) return std::nullopt;
  return view_of(*a, db::sessions_of_athlete(database_, id));
}

std::vector<api::AthleteView> AthleteRecords::list() const {
  std::vector<api::AthleteView> out;
  for (const db::StoredAthlete& a : db::list_athletes(database_))
    out.push_back(view_of(a, db::sessions_of_athlete(database_, a.id)));
  return out;
}

api::AthleteReply AthleteRecords::create(const api::AthleteFields& fields) {
  const std::int64_t id = db::create_athlete(database_, new_athlete(fields));
  return {api::Outcome::created, "", view(id)};
}

api::AthleteReply AthleteRecords::get(std::int64_t id) const {
  std::optional<api::AthleteView> v = view(id);
  if (!v) return {api::Outcome::not_found, no_athlete(id), {}};
  return {api::Outcome::ok, "", std::move(v)};
}

api::AthleteReply AthleteRecords::update(std::int64_t id, const api::AthleteFields& fields) {
  if (!db::update_athlete(database_, id, new_athlete(fields))) return {api::Outcome::not_found, no_athlete(id), {}};
  return {api::Outcome::ok, "", view(id)};
}

api::AthleteReply AthleteRecords::remove(std::int64_t id, bool cascade) {
  switch (db::delete_athlete(database_, id, cascade)) {
    case db::DeleteOutcome::deleted: return {api::Outcome::deleted, "", {}};
    case db::DeleteOutcome::not_found: return {api::Outcome::not_found, no_athlete(id), {}};
    case db::DeleteOutcome::has_sessions:
      return {api::Outcome::conflict,
              "athlete " + std::to_string(id) + " has sessions: delete with ?cascade=true to erase them too", {}};
    case db::DeleteOutcome::live: break;
  }
  return {api::Outcome::conflict, "a session of athlete " + std::to_string(id) + " is running; stop it first", {}};
}

api::ExportReply AthleteRecords::export_all(std::int64_t id) const {
  const std::optional<api::AthleteView> a = view(id);
  api::ExportReply r;
  if (!a) {
    r.outcome = api::Outcome::not_found;
    r.message = no_athlete(id);
    return r;
  }
  nlohmann::ordered_json sessions = nlohmann::ordered_json::array();
  for (std::int64_t s : a->sessions) {
    nlohmann::ordered_json one;
    const std::optional<api::SessionView> v = session_view_(s);
    one["session"] = v ? nlohmann::ordered_json(api::to_json(*v)) : nlohmann::ordered_json(nullptr);
    nlohmann::ordered_json breaths = nlohmann::ordered_json::array(), events = nlohmann::ordered_json::array(),
                           snapshots = nlohmann::ordered_json::array(), models = nlohmann::ordered_json::array();
    db::for_each_breath(database_, s, [&](const db::StoredBreath& b) { breaths.push_back(breath_json(b)); });
    db::for_each_event(database_, s, [&](const db::StoredEvent& e) {
      events.push_back(event_json(e.seq, e.t_s, e.event_class, e.payload_json));
    });
    db::for_each_snapshot(database_, s, [&](const db::StoredSnapshot& m) {
      nlohmann::ordered_json j = event_json(m.seq, m.t_s, "model", m.json);
      j["output"] = db::to_text(m.output);
      snapshots.push_back(std::move(j));
    });
    db::for_each_model(database_, s, [&](const db::StoredModel& m) {
      nlohmann::ordered_json j{{"seq", m.seq}, {"output", db::to_text(m.output)}, {"kind", m.kind}};
      j["model"] = nlohmann::ordered_json::parse(m.json, nullptr, false);
      j["options"] = nlohmann::ordered_json::parse(m.options_json, nullptr, false);
      models.push_back(std::move(j));
    });
    // The raw IMU is counted, one small row per chunk (the samples stay in the file).
    std::int64_t chunks = 0, samples = 0;
    db::Statement c = database_.prepare("SELECT count(*), total(sample_count) FROM imu_chunks WHERE session_id = ?");
    c.bind(1, s);
    if (c.step()) {
      chunks = c.column_int(0);
      samples = static_cast<std::int64_t>(c.column_double(1));
    }
    one["breaths"] = std::move(breaths);
    one["events"] = std::move(events);
    one["snapshots"] = std::move(snapshots);
    one["models"] = std::move(models);
    const std::optional<db::StoredGrid> g = db::read_grid(database_, s);
    one["grid_csv"] = g ? nlohmann::ordered_json(g->csv) : nlohmann::ordered_json(nullptr);
    one["imu"] = {{"chunks", chunks}, {"samples", samples}};
    sessions.push_back(std::move(one));
  }
  nlohmann::ordered_json doc{{"format", "physiod-athlete-export"},
                             {"version", 1},
                             {"exported_utc", text::utc_text(std::chrono::system_clock::now())}};
  doc["athlete"] = api::to_json(*a);
  doc["sessions"] = std::move(sessions);
  r.content_type = "application/json";
  r.filename = "athlete-" + std::to_string(id) + ".json";
  r.body = api::json_text(doc);
  return r;
}

}  // namespace physiod::daemon::records
