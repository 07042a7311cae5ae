// Sessions as the API sees them (see session_manager.h).
#include "daemon/session/session_manager.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "api/json_text.h"
#include "daemon/records/athlete_records.h"
#include "daemon/records/calibration_records.h"
#include "daemon/session/event_rows.h"
#include "daemon/session/session_stages.h"
#include "daemon/session/stored_inputs.h"
#include "db/boot_clock.h"
#include "db/session_store.h"
#include "model/protocol/controller.h"
#include "model/text/number_format.h"
#include "model/text/utc_time.h"

namespace physiod::daemon::session {
namespace {

std::string now_utc() { return text::utc_text(std::chrono::system_clock::now()); }

// The athlete's age now: as entered, or from the birth year (this year's minus it).
std::optional<double> age_of(const db::NewAthlete& a, std::chrono::system_clock::time_point now) {
  if (a.age_years) return a.age_years;
  if (!a.birth_year) return std::nullopt;
  const int year = static_cast<int>(std::chrono::year_month_day(std::chrono::floor<std::chrono::days>(now)).year());
  return static_cast<double>(year - *a.birth_year);
}

// Whether the wall clock is synchronised (a gateway without a real-time clock boots at the
// last saved time): systemd-timesyncd creates this file at its first synchronisation
// (systemd-timesyncd.service(8)). adjtimex(2) would say it for any NTP daemon, but the
// unit's ProtectClock= and @system-service filter forbid it. Another NTP daemon: false.
constexpr const char* kTimesyncFlag = "/run/systemd/timesync/synchronized";
bool wall_clock_synchronized() {
  std::error_code ec;
  return std::filesystem::exists(kTimesyncFlag, ec);
}

// The protocol a session runs (METHOD.md; the controller's defaults), with the HRmax it uses.
std::string protocol_json(double hr_max_bpm, const char* source) {
  const protocol::ProtocolOptions o;
  return api::json_text(nlohmann::ordered_json{{"hr_max_bpm", hr_max_bpm},
                                               {"hr_max_source", source},
                                               {"lower_fraction", o.lower_fraction},
                                               {"upper_fraction", o.upper_fraction},
                                               {"stop_fraction", o.stop_fraction},
                                               {"session_s", o.session_s},
                                               {"baseline_s", o.baseline_s},
                                               {"recovery_s", o.recovery_s}});
}

}  // namespace

SessionManager::SessionManager(db::Database& database, InputQueue& pipeline, std::string software_version,
                               drivers::MonotonicClock clock, std::chrono::seconds resume_within)
    : database_(database), pipeline_(pipeline), software_version_(std::move(software_version)), clock_(clock) {
  // First, so that a resumed session's start comes after it (the session keeps its own).
  apply_active_calibration();
  if (const std::optional<db::StoredSession> live = db::find_live_session(database_))
    if (resume(*live, resume_within)) return;
  interrupted_at_start_ = db::mark_live_sessions_interrupted(database_, now_utc());
}

std::optional<std::int64_t> SessionManager::running() {
  forget_finished();
  if (live_) return live_;
  if (const std::optional<db::StoredSession> live = db::find_live_session(database_)) return live->id;
  return std::nullopt;
}

void SessionManager::apply_active_calibration() {
  SessionControl c{SessionControl::Kind::calibration, 0, clock_.now_ns(), "", {}};
  c.calibration = records::choose_active_calibration(database_).in_use;
  pipeline_.push(std::move(c));
}

bool SessionManager::resume(const db::StoredSession& s, std::chrono::seconds within) {
  if (!s.last_t_s || !s.last_commit_monotonic_ns || !s.last_commit_boot_id) return false;
  const std::string boot = db::boot_id();
  if (boot.empty() || boot != *s.last_commit_boot_id) return false;
  const double wall_gap_s = static_cast<double>(db::boot_monotonic_ns() - *s.last_commit_monotonic_ns) * 1e-9;
  if (wall_gap_s < 0.0 || wall_gap_s > static_cast<double>(within.count())) return false;
  // What the stages need to run it again, checked here so that the rebuild can only fail
  // on the file itself.
  const StoredStartRead read = read_stored_start(database_, s.id, false);
  if (!read.start) return false;
  if (s.last_seq == 0) {
    // Stopped before its first row was committed: nothing of it is stored, so it starts
    // again under its id, its clock at 0.
    SessionControl start = read.start->start;
    start.t_ns = clock_.now_ns();
    live_zero_ns_ = start.t_ns;
    pipeline_.push(std::move(start));
  } else {
    if (!read.start->imu_rate_hz) return false;  // rows, but not its start: cannot be run again
    SessionResume r;
    // The session clock ran speed times the wall clock while no daemon was there.
    r.gap_s = wall_gap_s * clock_.speed();
    r.t_s = *s.last_t_s + r.gap_s;
    r.last_seq = s.last_seq;
    // The rebuild reads on its own connection, on the pipeline's thread (SQLite connections
    // are not shared between threads here); the file is migrated already, nothing is written.
    r.rebuild = [path = database_.path(), id = s.id, start = *read.start](SessionStages& stages) {
      db::OpenOptions o;
      o.check = db::CheckKind::none;
      const db::Database db = db::Database::open(path, o);
      stages.set_imu_rate(*start.imu_rate_hz);
      return feed_stored_inputs(db, id, start, [&stages](const MergedInput& m) { stages.process(m); });
    };
    // The stored start's athlete, protocol and calibration ride along, for fresh stages
    // should the rebuild fail.
    SessionControl c = read.start->start;
    c.kind = SessionControl::Kind::resume;
    c.t_ns = clock_.now_ns();
    live_zero_ns_ = c.t_ns - static_cast<std::int64_t>(std::llround(r.t_s * 1e9));
    c.resume = std::move(r);
    pipeline_.push(std::move(c));
  }
  live_ = s.id;
  live_started_utc_ = read.start->start.started_utc;
  resumed_at_start_ = s.id;
  resumed_after_s_ = wall_gap_s;
  return true;
}

api::SessionReply SessionManager::start(const api::SessionStart& r) {
  // Who climbs: a stored athlete, or the one the request enters (stored as a new one).
  db::NewAthlete athlete;
  std::optional<std::int64_t> athlete_id = r.athlete_id;
  if (athlete_id) {
    const std::optional<db::StoredAthlete> a = db::find_athlete(database_, *athlete_id);
    if (!a) return {api::Outcome::unprocessable, "no athlete " + std::to_string(*athlete_id), {}};
    athlete = a->athlete;
  } else {
    athlete = records::new_athlete(*r.athlete);
  }
  // HRmax: measured when known, else from age (seed eq. 5.1); an age from the birth year
  // is this year's minus it (a year high at most: HRmax by age 0.685 bpm low at most).
  const std::optional<double> measured =
      athlete.hr_max_source == db::HrMaxSource::measured ? athlete.hr_max_bpm : std::nullopt;
  const std::optional<double> age = age_of(athlete, std::chrono::system_clock::now());
  if (!measured && !age)
    return {api::Outcome::unprocessable,
            "athlete " + athlete.name + " has neither a measured HRmax nor an age or birth year: the zone is a "
                                        "fraction of HRmax",
            {}};
  if (!measured && (*age < protocol::kMinAgeYears || *age > protocol::kMaxAgeYears))
    return {api::Outcome::unprocessable,
            "athlete " + athlete.name + " is " + std::to_string(static_cast<int>(*age)) +
                " years old by the birth year: HRmax by age holds from " + std::to_string(int(protocol::kMinAgeYears)) +
                " to " + std::to_string(int(protocol::kMaxAgeYears)),
            {}};
  const double hr_max = measured ? *measured : protocol::hr_max_bpm_for_age(*age);
  const db::HrMaxSource hr_max_source = measured ? db::HrMaxSource::measured : db::HrMaxSource::age;
  if (!athlete_id) {
    athlete.hr_max_bpm = hr_max;
    athlete.hr_max_source = hr_max_source;
  }
  try {
    forget_finished();
    if (live_) {
      const std::optional<api::SessionView> v = load(*live_);
      return {api::Outcome::conflict,
              "session " + std::to_string(*live_) + " (started " + (v ? v->started_utc : std::string("?")) +
                  ") is running; stop it before starting another",
              {}};
    }
    if (const std::optional<db::StoredSession> live = db::find_live_session(database_))
      return {api::Outcome::conflict,
              "session " + std::to_string(live->id) + " (started " + live->session.started_utc +
                  ") is running; stop it before starting another",
              {}};
    // The calibration in use: the active one of each sensor, when the samples can take it
    // (else identity).
    const CalibrationChoice calibration = records::choose_active_calibration(database_);
    db::NewSession s;
    s.calibration_json = api::json_text(calibration.record);
    s.athlete_id = athlete_id ? *athlete_id : db::create_athlete(database_, athlete);
    // The session's UTC: the gateway's clock when it is synchronised, else the starting
    // client's when it sent one (a phone's clock is set from its network), else the
    // gateway's as it is (flagged by clock_synchronized = false).
    s.clock_synchronized = wall_clock_synchronized();
    const bool from_client = !*s.clock_synchronized && r.client_utc.has_value();
    const std::chrono::system_clock::time_point started = from_client ? *r.client_utc : std::chrono::system_clock::now();
    s.started_utc = text::utc_text(started);
    s.started_utc_source = from_client ? "client" : "gateway";
    s.protocol_json = protocol_json(hr_max, db::to_text(hr_max_source));
    s.software_version = software_version_;
    const std::int64_t id = db::create_session(database_, s);
    SessionControl start{SessionControl::Kind::start, id, clock_.now_ns(), "", {}};
    start.protocol.hr_max_bpm = measured;  // measured only; else the controller's own from age
    start.protocol.age_years = age;
    start.mass_kg = athlete.mass_kg;
    start.software = "physiod " + software_version_;
    start.calibration = calibration.in_use;
    start.calibration_warnings = calibration.warnings;
    start.started_utc = started;
    live_zero_ns_ = start.t_ns;
    live_started_utc_ = started;
    pipeline_.push(std::move(start));
    live_ = id;
    return {api::Outcome::created, "", load(id)};
  } catch (const db::SessionConflict& e) {
    return {api::Outcome::conflict, e.what(), {}};
  }
}

void SessionManager::forget_finished() {
  if (!live_) return;
  const std::optional<db::StoredSession> s = db::find_session(database_, *live_);
  if (!s || s->state == db::SessionState::stopped || s->state == db::SessionState::interrupted) live_.reset();
}

api::SessionReply SessionManager::stop(std::int64_t id) {
  std::optional<api::SessionView> v = load(id);
  if (!v) return {api::Outcome::not_found, "no session " + std::to_string(id), {}};
  forget_finished();
  if (live_ != id) {
    const std::string state = v->state == "running" || v->state == "recovering" ? "stopping" : v->state;
    return {api::Outcome::conflict, "session " + std::to_string(id) + " is not running (" + state + ")", {}};
  }
  const std::int64_t now_ns = clock_.now_ns();
  const std::string ended = text::utc_text(
      live_started_utc_ + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                              std::chrono::nanoseconds(now_ns - live_zero_ns_)));
  pipeline_.push(SessionControl{SessionControl::Kind::stop, id, now_ns, ended, {}});
  live_.reset();
  // The store records the stop behind the session's last rows (within a commit interval);
  // the reply says what it will hold.
  v->state = "stopped";
  v->ended_utc = ended;
  return {api::Outcome::ok, "", v};
}

api::SessionReply SessionManager::remove(std::int64_t id) {
  forget_finished();
  if (live_ == id) return {api::Outcome::conflict, "session " + std::to_string(id) + " is running; stop it first", {}};
  switch (db::delete_session(database_, id)) {
    case db::DeleteOutcome::deleted: return {api::Outcome::deleted, "", {}};
    case db::DeleteOutcome::not_found: return {api::Outcome::not_found, "no session " + std::to_string(id), {}};
    case db::DeleteOutcome::has_sessions:
    case db::DeleteOutcome::live: break;
  }
  return {api::Outcome::conflict,
          "session " + std::to_string(id) + " is stopping (its stop is not stored yet); try again in a second", {}};
}

api::MarkerReply SessionManager::mark(std::int64_t id, const api::MarkerRequest& r) {
  const std::optional<db::StoredSession> s = db::find_session(database_, id);
  if (!s) return {api::Outcome::not_found, "no session " + std::to_string(id), {}};
  forget_finished();
  if (live_ == id) {
    const std::int64_t now_ns = clock_.now_ns();
    const double now_s = static_cast<double>(now_ns - live_zero_ns_) * 1e-9;
    const double t_s = r.t_s.value_or(now_s);
    if (t_s > now_s)
      return {api::Outcome::unprocessable,
              "t_s " + text::shortest(t_s) + " is after the session's now (" + text::shortest(now_s) + " s)", {}};
    SessionControl c{SessionControl::Kind::marker, id, now_ns, "", {}};
    c.marker_text = r.text;
    c.marker_t_s = t_s;
    pipeline_.push(std::move(c));
    return {api::Outcome::created, "", api::MarkerView{id, t_s, r.text}};
  }
  if (s->state == db::SessionState::running || s->state == db::SessionState::recovering)
    return {api::Outcome::conflict,
            "session " + std::to_string(id) + " is stopping (its stop is not stored yet); try again in a second", {}};
  if (!r.t_s) return {api::Outcome::unprocessable, "session " + std::to_string(id) + " is finished: the marker needs its t_s", {}};
  const double end_s = s->last_t_s.value_or(0.0);
  if (*r.t_s > end_s)
    return {api::Outcome::unprocessable,
            "t_s " + text::shortest(*r.t_s) + " is after the session's end (" + text::shortest(end_s) + " s)", {}};
  const EventRow row = event_row_of_marker(*r.t_s, r.text);
  if (!db::append_finished_session_event(database_, id, row.t_s, row.event_class, row.payload_json))
    return {api::Outcome::conflict, "session " + std::to_string(id) + " is live", {}};
  return {api::Outcome::created, "", api::MarkerView{id, *r.t_s, r.text}};
}

api::SessionReply SessionManager::view(std::int64_t id) const {
  std::optional<api::SessionView> v = load(id);
  if (!v) return {api::Outcome::not_found, "no session " + std::to_string(id), {}};
  return {api::Outcome::ok, "", v};
}

api::SessionPage SessionManager::list(const api::SessionQuery& q) const {
  db::SessionListQuery dq;
  dq.limit = q.limit + 1;  // one more than asked: whether there is a next page
  dq.before_id = q.before;
  dq.athlete_name = q.athlete;
  if (q.from) dq.from_utc = text::utc_text(*q.from);
  if (q.to) dq.to_utc = text::utc_text(*q.to);
  std::vector<std::int64_t> ids = db::list_session_ids(database_, dq);
  api::SessionPage page;
  const bool more = static_cast<int>(ids.size()) > q.limit;
  if (more) ids.resize(static_cast<std::size_t>(q.limit));
  for (std::int64_t id : ids)
    if (std::optional<api::SessionView> v = load(id)) page.sessions.push_back(std::move(*v));
  if (more && !ids.empty()) page.next_before = ids.back();
  return page;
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
  v.calibration_json = s->session.calibration_json;
  v.clock_synchronized = s->session.clock_synchronized;
  v.started_utc_source = s->session.started_utc_source;
  v.athlete_id = s->session.athlete_id;
  if (s->session.athlete_id)
    if (const std::optional<db::StoredAthlete> a = db::find_athlete(database_, *s->session.athlete_id)) {
      v.athlete = a->athlete.name;
      v.age_years = a->athlete.age_years;
      v.mass_kg = a->athlete.mass_kg;
      v.hr_max_bpm = a->athlete.hr_max_bpm;
      v.hr_max_source = a->athlete.hr_max_source ? db::to_text(*a->athlete.hr_max_source) : "";
    }
  // The HRmax the session ran with, whatever was edited in the athlete since.
  const nlohmann::json protocol = nlohmann::json::parse(s->session.protocol_json, nullptr, false);
  if (protocol.is_object() && protocol.contains("hr_max_bpm") && protocol["hr_max_bpm"].is_number() &&
      protocol.contains("hr_max_source") && protocol["hr_max_source"].is_string()) {
    v.hr_max_bpm = protocol["hr_max_bpm"].get<double>();
    v.hr_max_source = protocol["hr_max_source"].get<std::string>();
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
  v.summary = summary(id, s->last_t_s.value_or(0.0), protocol);
  return v;
}

api::SessionSummary SessionManager::summary(std::int64_t id, double last_t_s, const nlohmann::json& protocol) const {
  api::SessionSummary m;
  m.duration_s = last_t_s;
  // The protocol's events (protocol_json.cpp: "event" the controller's kind, "periods").
  db::Statement c = database_.prepare(
      "SELECT COALESCE(MAX(json_extract(payload_json, '$.periods')), 0), "
      "COALESCE(SUM(json_extract(payload_json, '$.event') = 'cue'), 0), "
      "COALESCE(SUM(json_extract(payload_json, '$.event') = 'cue_followed'), 0), "
      "COALESCE(SUM(json_extract(payload_json, '$.event') = 'cue_not_followed'), 0) "
      "FROM events WHERE session_id = ? AND class = 'cue'");
  c.bind(1, id);
  if (c.step()) {
    m.periods = static_cast<int>(c.column_int(0));
    m.cues_given = static_cast<int>(c.column_int(1));
    m.cues_followed = static_cast<int>(c.column_int(2));
    m.cues_not_followed = static_cast<int>(c.column_int(3));
  }
  // Time in zone from the stored breaths' heart rates against the thresholds the session
  // ran with (its protocol_json); a breath without HR leaves its interval out.
  const auto number = [&protocol](const char* k) {
    return protocol.is_object() && protocol.contains(k) && protocol[k].is_number() ? protocol[k].get<double>() : 0.0;
  };
  const double hr_max = number("hr_max_bpm"), lower = number("lower_fraction") * hr_max,
               upper = number("upper_fraction") * hr_max;
  if (hr_max > 0.0) {
    db::Statement b = database_.prepare("SELECT t_s, hr_bpm FROM breaths WHERE session_id = ? ORDER BY t_s");
    b.bind(1, id);
    std::optional<std::pair<double, std::optional<double>>> previous;
    const auto add = [&](double to_s) {
      if (!previous || !previous->second) return;
      const double dt = to_s - previous->first, hr = *previous->second;
      (hr < lower ? m.below_zone_s : hr > upper ? m.above_zone_s : m.in_zone_s) += dt;
    };
    while (b.step()) {
      const double t = b.column_double(0);
      add(t);
      previous = {t, b.column_is_null(1) ? std::nullopt : std::optional<double>(b.column_double(1))};
    }
  }
  db::Statement d = database_.prepare(
      "SELECT t_s, json_extract(payload_json, '$.device'), json_extract(payload_json, '$.state'), "
      "json_extract(payload_json, '$.message') FROM events WHERE session_id = ? AND class = 'device' ORDER BY seq");
  d.bind(1, id);
  while (d.step()) {
    ++m.device_problem_count;
    if (static_cast<int>(m.device_problems.size()) < api::SessionSummary::kMaxListedProblems)
      m.device_problems.push_back({d.column_double(0), d.column_text(1), d.column_text(2), d.column_text(3)});
  }
  return m;
}

}  // namespace physiod::daemon::session
