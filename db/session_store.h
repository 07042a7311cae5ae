// Typed repository functions of the session store: athletes, sessions and their state,
// calibrations, the last committed sequence number, and retention of raw IMU.
// Every function runs on the connection it is given; one that writes more than one
// statement does so in its own transaction. Errors are DbError naming the database file.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/database.h"
#include "db/rows.h"

namespace physiod::db {

// A session start while one is running (or recovering): names the running one.
class SessionConflict : public DbError {
 public:
  SessionConflict(const std::string& what, std::int64_t running_id)
      : DbError(what, SQLITE_CONSTRAINT), running_id_(running_id) {}
  std::int64_t running_session_id() const { return running_id_; }

 private:
  std::int64_t running_id_;
};

// Athletes. A create or update throws DbError on an athlete without a name or with an
// HRmax without its source; update_athlete returns false when there is no such athlete.
std::int64_t create_athlete(Database& db, const NewAthlete& athlete);
bool update_athlete(Database& db, std::int64_t id, const NewAthlete& athlete);
std::optional<StoredAthlete> find_athlete(const Database& db, std::int64_t id);
std::vector<StoredAthlete> find_athletes_by_name(const Database& db, std::string_view name);
std::vector<StoredAthlete> list_athletes(const Database& db);  // by id
std::vector<std::int64_t> sessions_of_athlete(const Database& db, std::int64_t athlete_id);  // by id

// Erasures (health data): in one transaction, with the deleted content overwritten in the
// file (PRAGMA secure_delete) and the WAL truncated after it when no reader pins it.
// A session goes with every row of it (breaths, events, raw IMU, snapshots, models); a
// live one (running, recovering) is never deleted. An athlete with sessions is deleted
// only with cascade, which deletes the sessions first.
enum class DeleteOutcome { deleted, not_found, has_sessions, live };
DeleteOutcome delete_athlete(Database& db, std::int64_t id, bool cascade);
DeleteOutcome delete_session(Database& db, std::int64_t id);

// An event added to a finished session (stopped or interrupted: the pipeline writes no
// more of it), e.g. a coach's marker afterwards: the session's next sequence number, in
// one transaction with sessions.last_seq. None when there is no such session or it is live
// (its events go through the pipeline, which owns its sequence numbers).
std::optional<std::int64_t> append_finished_session_event(Database& db, std::int64_t session_id, double t_s,
                                                         std::string_view event_class, std::string_view payload_json);

// Creates a session in state running, stamped as committed at session time 0 (its boot
// and monotonic clock, db/boot_clock.h). Throws SessionConflict if one is running or
// recovering (the check and the insert are one transaction; a unique partial index backs it).
std::int64_t create_session(Database& db, const NewSession& session);
std::optional<StoredSession> find_session(const Database& db, std::int64_t id);
// The running or recovering session, if any.
std::optional<StoredSession> find_live_session(const Database& db);

// Which sessions a list asks for: newest first (by id, the order they were created in,
// whatever the clocks that dated them), at most `limit`, those below `before_id` (the
// page's cursor), of the athlete named exactly so, started in [from_utc, to_utc) (texts
// as utc_text writes them, model/text/utc_time.h, so that they compare as times).
struct SessionListQuery {
  int limit = 20;
  std::optional<std::int64_t> before_id;
  std::optional<std::string> athlete_name;
  std::optional<std::string> from_utc, to_utc;
};
std::vector<std::int64_t> list_session_ids(const Database& db, const SessionListQuery& query);
// Sets the state; ended_utc is written when given (stopped, interrupted). Throws DbError
// if there is no such session, or if it is finished (stopped or interrupted) and state
// is another one.
void set_session_state(Database& db, std::int64_t session_id, SessionState state,
                       std::optional<std::string> ended_utc = std::nullopt);
// Marks every running or recovering session interrupted (at start-up, when a session is
// not resumed); returns how many.
int mark_live_sessions_interrupted(Database& db, const std::string& ended_utc);

// The highest sequence number committed for the session (0 if none): the writer keeps
// sessions.last_seq in the same transaction as the rows.
std::int64_t last_committed_seq(const Database& db, std::int64_t session_id);

std::int64_t add_calibration(Database& db, const std::string& created_utc, const std::string& json);
// The stored calibrations, newest first, each with whether it is its sensor's active one.
std::vector<StoredCalibration> list_calibrations(const Database& db);
std::optional<StoredCalibration> find_calibration(const Database& db, std::int64_t id);
// Makes calibration `id` its sensor's active one (the sensor: its JSON's "sensor" member,
// "accel" or "mag"); false when there is no such calibration or its JSON names no sensor.
bool activate_calibration(Database& db, std::int64_t id, const std::string& activated_utc);
// The active calibration of a sensor ("accel", "mag"): the one sessions use.
std::optional<StoredCalibration> active_calibration(const Database& db, std::string_view sensor);

// Retention: deletes the raw IMU chunks of sessions started more than keep ago (breaths,
// events, snapshots and models are kept; a live session is never touched). Returns the number of chunks deleted. The
// freed pages are reused by later sessions (no VACUUM: it would rewrite the whole file).
std::int64_t delete_imu_chunks_older_than(Database& db, std::chrono::days keep,
                                          std::chrono::system_clock::time_point now);

}  // namespace physiod::db
