// Athletes, sessions, calibrations and retention.
#include "db/session_store.h"

#include "db/appender.h"
#include "db/boot_clock.h"
#include "model/text/utc_time.h"

namespace physiod::db {
namespace {

constexpr std::string_view kSessionColumns =
    "id, athlete_id, started_utc, protocol_json, calibration_json, software_version, notes, ended_utc, state, "
    "last_seq, last_commit_utc, last_t_s, last_commit_boot_id, last_commit_monotonic_ns, clock_synchronized, "
    "started_utc_source";

SessionState state_from_text(const std::string& s, const Database& db) {
  if (s == "running") return SessionState::running;
  if (s == "recovering") return SessionState::recovering;
  if (s == "stopped") return SessionState::stopped;
  if (s == "interrupted") return SessionState::interrupted;
  throw DbError("database " + db.path().string() + ": unknown session state '" + s + "'");
}

std::optional<std::string> optional_text(const Statement& s, int i) {
  if (s.column_is_null(i)) return std::nullopt;
  return s.column_text(i);
}

StoredSession read_session(const Statement& s, const Database& db) {
  StoredSession out;
  out.id = s.column_int(0);
  if (!s.column_is_null(1)) out.session.athlete_id = s.column_int(1);
  out.session.started_utc = s.column_text(2);
  out.session.protocol_json = s.column_text(3);
  out.session.calibration_json = s.column_text(4);
  out.session.software_version = s.column_text(5);
  out.session.notes = s.column_text(6);
  out.ended_utc = optional_text(s, 7);
  out.state = state_from_text(s.column_text(8), db);
  out.last_seq = s.column_int(9);
  out.last_commit_utc = optional_text(s, 10);
  if (!s.column_is_null(11)) out.last_t_s = s.column_double(11);
  out.last_commit_boot_id = optional_text(s, 12);
  if (!s.column_is_null(13)) out.last_commit_monotonic_ns = s.column_int(13);
  if (!s.column_is_null(14)) out.session.clock_synchronized = s.column_int(14) != 0;
  if (!s.column_is_null(15)) out.session.started_utc_source = s.column_text(15);
  return out;
}

StoredAthlete read_athlete(const Statement& s, const Database& db) {
  StoredAthlete a;
  a.id = s.column_int(0);
  a.athlete.name = s.column_text(1);
  a.athlete.age_years = s.column_optional_double(2);
  a.athlete.mass_kg = s.column_optional_double(3);
  a.athlete.hr_max_bpm = s.column_optional_double(4);
  if (!s.column_is_null(5)) {
    const std::string src = s.column_text(5);
    if (src == "measured")
      a.athlete.hr_max_source = HrMaxSource::measured;
    else if (src == "age")
      a.athlete.hr_max_source = HrMaxSource::age;
    else
      throw DbError("database " + db.path().string() + ": unknown hr_max_source '" + src + "'");
  }
  a.created_utc = s.column_text(6);
  if (!s.column_is_null(7)) a.athlete.birth_year = static_cast<int>(s.column_int(7));
  a.athlete.notes = s.column_text(8);
  return a;
}

constexpr std::string_view kAthleteColumns =
    "id, name, age_years, mass_kg, hr_max_bpm, hr_max_source, created_utc, birth_year, notes";

void check_athlete(const Database& db, const NewAthlete& athlete) {
  if (athlete.name.empty()) throw DbError("database " + db.path().string() + ": an athlete needs a name");
  if (athlete.hr_max_bpm.has_value() != athlete.hr_max_source.has_value())
    throw DbError("database " + db.path().string() + ": athlete '" + athlete.name +
                  "': hr_max_bpm and hr_max_source go together (measured or from age)");
}

// Binds the athlete's fields to ?1 .. ?7 (name, age, mass, HRmax, its source, birth year, notes).
void bind_athlete(Statement& s, const NewAthlete& athlete) {
  s.bind(1, athlete.name).bind(2, athlete.age_years).bind(3, athlete.mass_kg).bind(4, athlete.hr_max_bpm);
  if (athlete.hr_max_source)
    s.bind(5, std::string_view(to_text(*athlete.hr_max_source)));
  else
    s.bind_null(5);
  if (athlete.birth_year)
    s.bind(6, std::int64_t{*athlete.birth_year});
  else
    s.bind_null(6);
  s.bind(7, athlete.notes);
}

bool is_live(SessionState s) { return s == SessionState::running || s == SessionState::recovering; }

// An erasure of health data leaves no copy in the file's free pages: secure_delete
// overwrites the deleted content with zeros (https://sqlite.org/pragma.html#pragma_secure_delete),
// for this connection and for as long as the erasure lasts. The WAL's older frames still
// hold the rows until the WAL restarts; a TRUNCATE checkpoint ends them at once when no
// reader pins them (else the next restart of the WAL overwrites them).
template <class Fn>
auto erasing(Database& db, Fn&& fn) {
  db.exec("PRAGMA secure_delete = ON");
  try {
    auto result = fn();
    db.exec("PRAGMA secure_delete = OFF");
    sqlite3_wal_checkpoint_v2(db.handle(), nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
    return result;
  } catch (...) {
    sqlite3_exec(db.handle(), "PRAGMA secure_delete = OFF", nullptr, nullptr, nullptr);
    throw;
  }
}

// Runs fn inside BEGIN IMMEDIATE ... COMMIT, rolling back on any exception.
template <class Fn>
auto in_transaction(Database& db, Fn&& fn) {
  db.exec("BEGIN IMMEDIATE");
  try {
    auto result = fn();
    db.exec("COMMIT");
    return result;
  } catch (...) {
    sqlite3_exec(db.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

}  // namespace

std::int64_t create_athlete(Database& db, const NewAthlete& athlete) {
  check_athlete(db, athlete);
  auto s = db.prepare(
      "INSERT INTO athletes (name, age_years, mass_kg, hr_max_bpm, hr_max_source, birth_year, notes) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  bind_athlete(s, athlete);
  s.run();
  return sqlite3_last_insert_rowid(db.handle());
}

bool update_athlete(Database& db, std::int64_t id, const NewAthlete& athlete) {
  check_athlete(db, athlete);
  auto s = db.prepare(
      "UPDATE athletes SET name = ?1, age_years = ?2, mass_kg = ?3, hr_max_bpm = ?4, hr_max_source = ?5, "
      "birth_year = ?6, notes = ?7 WHERE id = ?8");
  bind_athlete(s, athlete);
  s.bind(8, id).run();
  return sqlite3_changes(db.handle()) == 1;
}

std::optional<StoredAthlete> find_athlete(const Database& db, std::int64_t id) {
  auto s = db.prepare("SELECT " + std::string(kAthleteColumns) + " FROM athletes WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_athlete(s, db);
}

std::vector<StoredAthlete> find_athletes_by_name(const Database& db, std::string_view name) {
  auto s = db.prepare("SELECT " + std::string(kAthleteColumns) + " FROM athletes WHERE name = ? ORDER BY id");
  s.bind(1, name);
  std::vector<StoredAthlete> out;
  while (s.step()) out.push_back(read_athlete(s, db));
  return out;
}

std::vector<StoredAthlete> list_athletes(const Database& db) {
  auto s = db.prepare("SELECT " + std::string(kAthleteColumns) + " FROM athletes ORDER BY id");
  std::vector<StoredAthlete> out;
  while (s.step()) out.push_back(read_athlete(s, db));
  return out;
}

std::vector<std::int64_t> sessions_of_athlete(const Database& db, std::int64_t athlete_id) {
  auto s = db.prepare("SELECT id FROM sessions WHERE athlete_id = ? ORDER BY id");
  s.bind(1, athlete_id);
  std::vector<std::int64_t> ids;
  while (s.step()) ids.push_back(s.column_int(0));
  return ids;
}

DeleteOutcome delete_athlete(Database& db, std::int64_t id, bool cascade) {
  return erasing(db, [&] {
    return in_transaction(db, [&] {
      if (!find_athlete(db, id)) return DeleteOutcome::not_found;
      const std::vector<std::int64_t> sessions = sessions_of_athlete(db, id);
      if (!sessions.empty() && !cascade) return DeleteOutcome::has_sessions;
      for (std::int64_t s : sessions)
        if (const auto found = find_session(db, s); found && is_live(found->state)) return DeleteOutcome::live;
      // The sessions' rows go with them (ON DELETE CASCADE: breaths, events, raw IMU,
      // snapshots, models), then the athlete.
      db.prepare("DELETE FROM sessions WHERE athlete_id = ?").bind(1, id).run();
      db.prepare("DELETE FROM athletes WHERE id = ?").bind(1, id).run();
      return DeleteOutcome::deleted;
    });
  });
}

DeleteOutcome delete_session(Database& db, std::int64_t id) {
  return erasing(db, [&] {
    return in_transaction(db, [&] {
      const std::optional<StoredSession> s = find_session(db, id);
      if (!s) return DeleteOutcome::not_found;
      if (is_live(s->state)) return DeleteOutcome::live;
      db.prepare("DELETE FROM sessions WHERE id = ?").bind(1, id).run();
      return DeleteOutcome::deleted;
    });
  });
}

std::optional<std::int64_t> append_finished_session_event(Database& db, std::int64_t session_id, double t_s,
                                                         std::string_view event_class, std::string_view payload_json) {
  return in_transaction(db, [&]() -> std::optional<std::int64_t> {
    const std::optional<StoredSession> s = find_session(db, session_id);
    if (!s || is_live(s->state)) return std::nullopt;
    const std::int64_t seq = s->last_seq + 1;
    db.prepare("INSERT INTO events (session_id, seq, t_s, class, payload_json) VALUES (?, ?, ?, ?, ?)")
        .bind(1, session_id)
        .bind(2, seq)
        .bind(3, t_s)
        .bind(4, event_class)
        .bind(5, payload_json)
        .run();
    db.prepare("UPDATE sessions SET last_seq = ? WHERE id = ?").bind(1, seq).bind(2, session_id).run();
    return seq;
  });
}

std::int64_t create_session(Database& db, const NewSession& session) {
  return in_transaction(db, [&] {
    if (const auto live = find_live_session(db)) {
      throw SessionConflict("database " + db.path().string() + ": session " + std::to_string(live->id) + " (started " +
                                live->session.started_utc + ") is " + to_text(live->state) +
                                "; stop it before starting another",
                            live->id);
    }
    auto s = db.prepare(
        "INSERT INTO sessions (athlete_id, started_utc, protocol_json, calibration_json, software_version, notes, "
        "state, last_t_s, last_commit_boot_id, last_commit_monotonic_ns, clock_synchronized, started_utc_source) "
        "VALUES (?, ?, ?, ?, ?, ?, 'running', 0, ?, ?, ?, ?)");
    if (session.athlete_id)
      s.bind(1, *session.athlete_id);
    else
      s.bind_null(1);
    s.bind(2, session.started_utc)
        .bind(3, session.protocol_json)
        .bind(4, session.calibration_json)
        .bind(5, session.software_version)
        .bind(6, session.notes);
    // The creation is the session's first commit (session time 0), for a resume that
    // comes before any row is (rows.h StoredSession::last_t_s).
    const std::string boot = boot_id();
    if (boot.empty())
      s.bind_null(7);
    else
      s.bind(7, boot);
    s.bind(8, boot_monotonic_ns());
    if (session.clock_synchronized)
      s.bind(9, std::int64_t{*session.clock_synchronized ? 1 : 0});
    else
      s.bind_null(9);
    if (session.started_utc_source.empty())
      s.bind_null(10);
    else
      s.bind(10, session.started_utc_source);
    s.run();
    return sqlite3_last_insert_rowid(db.handle());
  });
}

std::optional<StoredSession> find_session(const Database& db, std::int64_t id) {
  auto s = db.prepare("SELECT " + std::string(kSessionColumns) + " FROM sessions WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_session(s, db);
}

std::optional<StoredSession> find_live_session(const Database& db) {
  auto s = db.prepare("SELECT " + std::string(kSessionColumns) +
                      " FROM sessions WHERE state IN ('running', 'recovering') ORDER BY id LIMIT 1");
  if (!s.step()) return std::nullopt;
  return read_session(s, db);
}

std::vector<std::int64_t> list_session_ids(const Database& db, const SessionListQuery& q) {
  // A session made before migration 2 has its athlete's name in sessions.athlete only.
  auto s = db.prepare(
      "SELECT s.id FROM sessions s LEFT JOIN athletes a ON a.id = s.athlete_id "
      "WHERE (?1 IS NULL OR s.id < ?1) AND (?2 IS NULL OR coalesce(a.name, s.athlete) = ?2) "
      "AND (?3 IS NULL OR s.started_utc >= ?3) AND (?4 IS NULL OR s.started_utc < ?4) "
      "ORDER BY s.id DESC LIMIT ?5");
  if (q.before_id) s.bind(1, *q.before_id); else s.bind_null(1);
  if (q.athlete_name) s.bind(2, std::string_view(*q.athlete_name)); else s.bind_null(2);
  if (q.from_utc) s.bind(3, std::string_view(*q.from_utc)); else s.bind_null(3);
  if (q.to_utc) s.bind(4, std::string_view(*q.to_utc)); else s.bind_null(4);
  s.bind(5, static_cast<std::int64_t>(q.limit));
  std::vector<std::int64_t> ids;
  while (s.step()) ids.push_back(s.column_int(0));
  return ids;
}

void set_session_state(Database& db, std::int64_t session_id, SessionState state,
                       std::optional<std::string> ended_utc) {
  Appender(db).set_state(session_id, state, ended_utc);
}

int mark_live_sessions_interrupted(Database& db, const std::string& ended_utc) {
  auto s = db.prepare(
      "UPDATE sessions SET state = 'interrupted', ended_utc = coalesce(ended_utc, ?) "
      "WHERE state IN ('running', 'recovering')");
  s.bind(1, ended_utc).run();
  return sqlite3_changes(db.handle());
}

std::int64_t last_committed_seq(const Database& db, std::int64_t session_id) {
  auto s = db.prepare("SELECT last_seq FROM sessions WHERE id = ?");
  s.bind(1, session_id);
  if (!s.step()) throw DbError("database " + db.path().string() + ": no session " + std::to_string(session_id));
  return s.column_int(0);
}

std::int64_t add_calibration(Database& db, const std::string& created_utc, const std::string& json) {
  db.prepare("INSERT INTO calibrations (created_utc, json) VALUES (?, ?)").bind(1, created_utc).bind(2, json).run();
  return sqlite3_last_insert_rowid(db.handle());
}

namespace {

constexpr std::string_view kCalibrationColumns =
    "SELECT c.id, c.created_utc, c.json, a.calibration_id IS NOT NULL FROM calibrations c "
    "LEFT JOIN active_calibrations a ON a.calibration_id = c.id ";

StoredCalibration calibration_row(const Statement& s) {
  return StoredCalibration{s.column_int(0), s.column_text(1), s.column_text(2), s.column_int(3) != 0};
}

}  // namespace

std::vector<StoredCalibration> list_calibrations(const Database& db) {
  auto s = db.prepare(std::string(kCalibrationColumns) + "ORDER BY c.id DESC");
  std::vector<StoredCalibration> out;
  while (s.step()) out.push_back(calibration_row(s));
  return out;
}

std::optional<StoredCalibration> find_calibration(const Database& db, std::int64_t id) {
  auto s = db.prepare(std::string(kCalibrationColumns) + "WHERE c.id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return calibration_row(s);
}

bool activate_calibration(Database& db, std::int64_t id, const std::string& activated_utc) {
  auto s = db.prepare(
      "INSERT INTO active_calibrations (sensor, calibration_id, activated_utc) "
      "SELECT json_extract(json, '$.sensor'), id, ? FROM calibrations "
      "WHERE id = ? AND json_valid(json) AND json_extract(json, '$.sensor') IN ('accel', 'mag') "
      "ON CONFLICT(sensor) DO UPDATE SET calibration_id = excluded.calibration_id, activated_utc = excluded.activated_utc");
  s.bind(1, activated_utc).bind(2, id).run();
  return sqlite3_changes(db.handle()) == 1;
}

std::optional<StoredCalibration> active_calibration(const Database& db, std::string_view sensor) {
  auto s = db.prepare(std::string(kCalibrationColumns) + "WHERE a.sensor = ?");
  s.bind(1, sensor);
  if (!s.step()) return std::nullopt;
  return calibration_row(s);
}

std::int64_t delete_imu_chunks_older_than(Database& db, std::chrono::days keep,
                                          std::chrono::system_clock::time_point now) {
  const std::string cutoff = text::utc_text(now - keep);
  // ISO 8601 UTC text of one format orders as time does.
  auto s = db.prepare(
      "DELETE FROM imu_chunks WHERE session_id IN (SELECT id FROM sessions WHERE started_utc < ? "
      "AND state NOT IN ('running', 'recovering'))");
  s.bind(1, cutoff).run();
  return sqlite3_changes(db.handle());
}

}  // namespace physiod::db
