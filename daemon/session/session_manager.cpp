// Sessions as the API sees them (see session_manager.h).
#include "daemon/session/session_manager.h"

#include <chrono>

#include "api/json_text.h"
#include "db/session_store.h"
#include "model/protocol/controller.h"

namespace physiod::daemon::session {
namespace {

std::string now_utc() { return db::utc_text(std::chrono::system_clock::now()); }

// The protocol a session runs (METHOD.md; the controller's defaults), with the HRmax it uses.
std::string protocol_json(double hr_max_bpm, const char* source) {
  const protocol::ProtocolOptions o;
  return api::json_text(nlohmann::ordered_json{{"hr_max_bpm", hr_max_bpm},
                                               {"hr_max_source", source},
                                               {"lower_fraction", o.lower_fraction},
                                               {"upper_fraction", o.upper_fraction},
                                               {"stop_fraction", o.stop_fraction},
                                               {"session_s", o.session_s}});
}

}  // namespace

SessionManager::SessionManager(db::Database& database, InputQueue& pipeline, std::string software_version,
                               drivers::MonotonicClock clock)
    : database_(database), pipeline_(pipeline), software_version_(std::move(software_version)), clock_(clock) {
  interrupted_at_start_ = db::mark_live_sessions_interrupted(database_, now_utc());
}

api::SessionReply SessionManager::start(const api::SessionStart& r) {
  db::NewAthlete athlete;
  athlete.name = r.athlete;
  athlete.age_years = r.age_years;
  athlete.mass_kg = r.mass_kg;
  // HRmax: measured when given, else from age (seed eq. 5.1); the request parser made
  // sure one of them is there.
  athlete.hr_max_bpm = r.hr_max_bpm ? *r.hr_max_bpm : protocol::hr_max_bpm_for_age(*r.age_years);
  athlete.hr_max_source = r.hr_max_bpm ? db::HrMaxSource::measured : db::HrMaxSource::age;
  try {
    if (live_) {
      const std::optional<api::SessionView> v = load(*live_);
      return {api::SessionOutcome::conflict,
              "session " + std::to_string(*live_) + " (started " + (v ? v->started_utc : std::string("?")) +
                  ") is running; stop it before starting another",
              {}};
    }
    if (const std::optional<db::StoredSession> live = db::find_live_session(database_))
      return {api::SessionOutcome::conflict,
              "session " + std::to_string(live->id) + " (started " + live->session.started_utc +
                  ") is running; stop it before starting another",
              {}};
    db::NewSession s;
    s.athlete_id = db::create_athlete(database_, athlete);
    s.started_utc = now_utc();
    s.protocol_json = protocol_json(*athlete.hr_max_bpm, db::to_text(*athlete.hr_max_source));
    s.software_version = software_version_;
    const std::int64_t id = db::create_session(database_, s);
    SessionControl start{SessionControl::Kind::start, id, clock_.now_ns(), "", {}};
    start.protocol.hr_max_bpm = r.hr_max_bpm;  // measured only; else the controller's own from age
    start.protocol.age_years = r.age_years;
    start.mass_kg = r.mass_kg;
    start.software = "physiod " + software_version_;
    pipeline_.push(std::move(start));
    live_ = id;
    return {api::SessionOutcome::created, "", load(id)};
  } catch (const db::SessionConflict& e) {
    return {api::SessionOutcome::conflict, e.what(), {}};
  }
}

api::SessionReply SessionManager::stop(std::int64_t id) {
  std::optional<api::SessionView> v = load(id);
  if (!v) return {api::SessionOutcome::not_found, "no session " + std::to_string(id), {}};
  if (live_ != id) {
    const std::string state = v->state == "running" || v->state == "recovering" ? "stopping" : v->state;
    return {api::SessionOutcome::conflict, "session " + std::to_string(id) + " is not running (" + state + ")", {}};
  }
  const std::string ended = now_utc();
  pipeline_.push(SessionControl{SessionControl::Kind::stop, id, clock_.now_ns(), ended, {}});
  live_.reset();
  // The store records the stop behind the session's last rows (within a commit interval);
  // the reply says what it will hold.
  v->state = "stopped";
  v->ended_utc = ended;
  return {api::SessionOutcome::ok, "", v};
}

api::SessionReply SessionManager::view(std::int64_t id) const {
  std::optional<api::SessionView> v = load(id);
  if (!v) return {api::SessionOutcome::not_found, "no session " + std::to_string(id), {}};
  return {api::SessionOutcome::ok, "", v};
}

std::optional<api::SessionView> SessionManager::load(std::int64_t id) const {
  const std::optional<db::StoredSession> s = db::find_session(database_, id);
  if (!s) return std::nullopt;
  api::SessionView v;
  v.id = s->id;
  v.state = db::to_text(s->state);
  v.started_utc = s->session.started_utc;
  v.ended_utc = s->ended_utc;
  v.software_version = s->session.software_version;
  v.last_seq = s->last_seq;
  if (s->session.athlete_id)
    if (const std::optional<db::StoredAthlete> a = db::find_athlete(database_, *s->session.athlete_id)) {
      v.athlete = a->athlete.name;
      v.age_years = a->athlete.age_years;
      v.mass_kg = a->athlete.mass_kg;
      v.hr_max_bpm = a->athlete.hr_max_bpm;
      v.hr_max_source = a->athlete.hr_max_source ? db::to_text(*a->athlete.hr_max_source) : "";
    }
  db::Statement b = database_.prepare("SELECT COUNT(*), TOTAL(vo2_ml_min) FROM breaths WHERE session_id = ?");
  b.bind(1, id);
  if (b.step()) {
    v.breaths = b.column_int(0);
    v.vo2_sum_ml_min = b.column_double(1);
  }
  db::Statement e = database_.prepare("SELECT COUNT(*) FROM events WHERE session_id = ?");
  e.bind(1, id);
  if (e.step()) v.events = e.column_int(0);
  return v;
}

}  // namespace physiod::daemon::session
