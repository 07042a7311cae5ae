// The interface api/ needs from the rest of physiod. The daemon implements it;
// tests implement it with fixed values. Calls come from the server's thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "api/calibration_reference.h"
#include "api/calibration_views.h"
#include "api/fault_counters.h"

namespace physiod::api {

struct DatabaseHealth {
  std::string path;
  std::string state;          // "open", "error"
  int schema_version = 0;
  std::string journal_mode;
  bool foreign_keys = false;
  std::string integrity;      // "ok" or SQLite's first complaint
};

struct DeviceHealth {
  std::string name;           // "imu", "gas"
  std::string source;         // "simulated", "hardware"
  std::string state;          // drivers::DeviceState name
  std::string detail;
};

// The session store's writer and the pipeline in front of it (db/store_writer.h,
// daemon/session/session_pipeline.h).
struct StoreHealth {
  std::int64_t last_committed_seq = 0;  // the highest sequence number committed (any session)
  std::uint64_t commits = 0;
  bool disk_full = false;               // writes wait in memory and are retried each second
  std::string last_error;               // empty when the last commit succeeded
  std::uint64_t dropped_imu_chunks = 0; // raw IMU not stored: the disk was slower than the data
  std::uint64_t queued_records = 0;     // breaths and events waiting for a commit
  std::uint64_t dropped_imu_batches = 0;  // pipeline input the IMU thread could not queue
  std::uint64_t late_inputs = 0;          // inputs later than the pipeline's watermark
};

struct HealthReport {
  std::string version;
  double uptime_s = 0.0;
  DatabaseHealth database;
  std::vector<DeviceHealth> devices;
  FaultReport faults;         // what the boundaries caught (fault_counters.h)
  StoreHealth store;
};

// An athlete as the coach enters them (POST /api/v1/athletes, PUT .../{id}, or inline in
// a session's start). Every number optional; a session needs HRmax or an age (birth year).
struct AthleteFields {
  std::string name;                  // 1..200 bytes of UTF-8
  std::optional<int> birth_year;     // 1900..2100 (an age goes stale, a birth year does not)
  std::optional<double> age_years;   // 10..100, when the birth year is not given
  std::optional<double> mass_kg;     // 20..300; models per kg when given
  std::optional<double> hr_max_bpm;  // measured HRmax, 100..240
  std::string notes;                 // the coach's, up to 4000 bytes
};

struct AthleteView {
  std::int64_t id = 0;
  AthleteFields fields;
  std::string hr_max_source;          // "measured", "age" (a session's start took it from age) or ""
  std::string created_utc;
  std::vector<std::int64_t> sessions;  // their sessions' ids, oldest first
};

// POST /api/v1/sessions: who climbs, a stored athlete (athlete_id) or one entered with the
// start (athlete, stored as a new athlete); exactly one of the two. The protocol's
// parameters are METHOD.md's defaults.
struct SessionStart {
  std::optional<std::int64_t> athlete_id;
  std::optional<AthleteFields> athlete;
  // The starting client's clock ("client_utc", RFC 3339): the session's UTC when the
  // gateway's own clock is not synchronised (a board without a real-time clock).
  std::optional<std::chrono::system_clock::time_point> client_utc;
};

// A device's state change or a gap in its samples during the session (its "device" events).
struct DeviceProblem {
  double t_s = 0.0;
  std::string device, state, message;
};
struct SessionSummary {
  double duration_s = 0.0;  // session time of its newest stored row
  int periods = 0;          // the protocol's completed up-down periods
  // The protocol's cues (go up, go down, stop) given, and those the athlete followed or not.
  int cues_given = 0, cues_followed = 0, cues_not_followed = 0;
  // Session seconds the heart rate spent below, in and above the zone (the protocol's
  // thresholds of the HRmax the session ran with), each breath's HR held until the next.
  double below_zone_s = 0.0, in_zone_s = 0.0, above_zone_s = 0.0;
  int device_problem_count = 0;
  std::vector<DeviceProblem> device_problems;  // the first kMaxListedProblems
  static constexpr int kMaxListedProblems = 20;
};

struct SessionView {
  std::int64_t id = 0;
  std::string state;                    // running, recovering, stopped, interrupted
  std::string started_utc;
  std::optional<std::string> ended_utc;
  std::string athlete;
  std::optional<std::int64_t> athlete_id;  // none for a session stored before athletes were
  std::optional<double> age_years, mass_kg, hr_max_bpm;
  std::string hr_max_source;            // "measured", "age" or "" (neither given)
  std::string software_version;
  std::int64_t breaths = 0;             // stored so far (committed)
  double vo2_sum_ml_min = 0.0;          // sum of the stored breaths' VO2 (a check total)
  std::int64_t events = 0;
  std::int64_t last_seq = 0;            // the last committed sequence number
  std::string calibration_json = "{}";  // the IMU calibration in use (sessions.calibration_json)
  std::optional<bool> clock_synchronized;  // the wall clock at the start; none: unknown
  std::string started_utc_source;          // "gateway", "client" (its client_utc) or "" (unknown)
  // What the stored rows say of the session so far (committed rows only).
  SessionSummary summary;
};

// How a request ended: ok (200), created (201), deleted (204 No Content), or the HTTP
// status of the refusal, with a message that says why.
enum class Outcome { ok, created, deleted, bad_request, not_found, conflict, unprocessable, too_many_requests };
struct SessionReply {
  Outcome outcome = Outcome::ok;
  std::string message;
  std::optional<SessionView> session;
};

// GET /api/v1/sessions: newest first, at most `limit` (1 to 100), below the cursor
// `before` (the last id of the page before), of the athlete named exactly `athlete`,
// started in [from, to).
struct SessionQuery {
  int limit = 20;
  std::optional<std::int64_t> before;
  std::optional<std::string> athlete;
  std::optional<std::chrono::system_clock::time_point> from, to;
};
struct SessionPage {
  std::vector<SessionView> sessions;
  std::optional<std::int64_t> next_before;  // the cursor of the next page; none: this is the last
};

struct AthleteReply {
  Outcome outcome = Outcome::ok;
  std::string message;
  std::optional<AthleteView> athlete;
};

// POST /api/v1/sessions/{id}/markers: the coach's note at a time of the session ("felt
// dizzy", "changed staircase"); t_s (session time, s) defaults to now for a running session
// and is required for a finished one.
struct MarkerRequest {
  std::string text;  // 1..500 bytes of UTF-8
  std::optional<double> t_s;
};
struct MarkerView {
  std::int64_t session_id = 0;
  double t_s = 0.0;
  std::string text;
};
struct MarkerReply {
  Outcome outcome = Outcome::ok;
  std::string message;
  std::optional<MarkerView> marker;
};

// A download (an athlete's export, a session's CSV or events): the body whole, its media
// type and the file name offered (Content-Disposition); session_state is the session's
// when the export is of one (sent as a header: a running session's export is what is
// stored so far).
struct ExportReply {
  Outcome outcome = Outcome::ok;
  std::string message;
  std::string content_type;
  std::string filename;
  std::string body;
  std::optional<std::string> session_state;
};

// GET /api/v1/sessions/{id}/imu: the raw IMU, written as it is read (chunked transfer
// encoding), one piece at a time whatever the session's length: `next` gives the body's
// next piece (the header first), nullopt at its end; it runs on the server's thread, and
// the server asks for the next piece only once the client has taken the last one.
enum class ImuFormat { csv, ndjson };
struct StreamedExport {
  Outcome outcome = Outcome::ok;
  std::string message;
  std::string content_type;
  std::string filename;
  std::optional<std::string> session_state;
  std::function<std::optional<std::string>()> next;
};

// The session exports of GET /api/v1/sessions/{id}/{breaths.csv, session.csv, events,
// models, models/vo2, models/vco2}.
enum class SessionExport { breaths_csv, session_csv, events, models, vo2_model, vco2_model };

// GET /api/v1/sessions/{id}/models/{output}?kernel=tc|ss|dc|di|auto&order=N: the output
// fitted again on the session's stored grid with its whole-session model's options, the
// kernel and order as asked (each left out: the stored one's).
enum class ModelOutput { vo2, vco2 };
struct RefitRequest {
  ModelOutput output = ModelOutput::vo2;
  std::optional<std::string> kernel;  // a kernel's name or "auto"
  std::optional<int> order;
};

struct CalibrationReply {
  Outcome outcome = Outcome::ok;
  std::string message;
  std::optional<CalibrationView> calibration;
};

// POST /api/v1/calibrations: the guided 12-pose procedure on the live IMU, judged against
// the reference (a location or a stated field, calibration_reference.h), each pose held
// still for hold_s (default: the procedure's, 2 s).
struct ProcedureRequest {
  ReferenceRequest reference;
  std::optional<double> hold_s;
};
// POST /api/v1/calibrations/procedure/{skip, retry, cancel, finish}.
enum class ProcedureCommand { skip, retry, cancel, finish };
struct ProcedureReply {
  Outcome outcome = Outcome::ok;
  std::string message;
  std::optional<ProcedureStatus> procedure;
};

// PUT /api/v1/simulation/imu (physiod --simulate only): the simulated IMU held still in a
// pose (pose_set.h: the up direction in the sensor frame, the heading of its reference
// axis), so that a test can tumble it through a calibration; DELETE gives it back to the
// simulated athlete's ankle.
struct SimulatedPose {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double heading_deg = 0.0;
};
struct SimulationReply {
  Outcome outcome = Outcome::ok;
  std::string message;
};

// Thrown by a backend call that cannot be answered now because the store cannot (its file
// locked by another process for longer than the wait, an I/O error, the disk full, the file
// unreadable): the router answers 503 with Retry-After, the message saying why. Anything
// else a backend throws is a bug (500, counted in faults.http_internal_errors).
class Unavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual HealthReport health() const = 0;
  // Starts a session (created), or says why not (bad_request, conflict: one is running).
  virtual SessionReply start_session(const SessionStart& request) = 0;
  // Stops the running session `id` (ok), or not_found / conflict (it is not running).
  virtual SessionReply stop_session(std::int64_t id) = 0;
  virtual SessionReply session(std::int64_t id) const = 0;
  virtual SessionPage sessions(const SessionQuery& query) const = 0;
  // Deletes a finished session with every row of it (deleted), or not_found / conflict (live).
  virtual SessionReply delete_session(std::int64_t id) = 0;
  virtual MarkerReply add_marker(std::int64_t session_id, const MarkerRequest& request) = 0;
  virtual ExportReply export_session(std::int64_t id, SessionExport what) const = 0;
  virtual StreamedExport export_imu(std::int64_t id, ImuFormat format) const = 0;

  virtual std::vector<AthleteView> athletes() const = 0;
  virtual AthleteReply create_athlete(const AthleteFields& fields) = 0;
  virtual AthleteReply athlete(std::int64_t id) const = 0;
  virtual AthleteReply update_athlete(std::int64_t id, const AthleteFields& fields) = 0;
  // deleted, not_found, or conflict (sessions without cascade; a live session either way).
  virtual AthleteReply delete_athlete(std::int64_t id, bool cascade) = 0;
  // Everything stored about the athlete, as one JSON document.
  virtual ExportReply export_athlete(std::int64_t id) const = 0;

  // The guided calibration: started (created) between sessions (conflict during one, or
  // while another runs), its state (not_found when none ever ran), and the coach's commands
  // (conflict when none runs; retry's pose from 1).
  virtual ProcedureReply start_calibration(const ProcedureRequest& request) = 0;
  virtual ProcedureReply calibration_procedure() const = 0;
  virtual ProcedureReply command_calibration(ProcedureCommand command, std::optional<int> pose) = 0;
  // The stored calibrations, newest first; one; one made active (conflict during a
  // session: a session's calibration is fixed for it); one made offline (`physio
  // calibrate`'s JSON: created, or unprocessable naming what is wrong with it).
  virtual std::vector<CalibrationView> calibrations() const = 0;
  virtual CalibrationReply calibration(std::int64_t id) const = 0;
  virtual CalibrationReply activate_calibration(std::int64_t id) = 0;
  virtual CalibrationReply import_calibration(const std::string& json) = 0;
  // A re-fit (the fitted-model JSON as the download), bounded in time (Unavailable when
  // it runs out); too_many_requests while another runs. Thread-safe: re-fits run on
  // threads of their own (ServerOptions::refit), so that one computing holds up neither
  // the other routes nor the watch.
  virtual ExportReply refit_model(std::int64_t session_id, const RefitRequest& request) const = 0;
  // --simulate only (not_found otherwise): a pose to hold, or none (back on the ankle).
  virtual SimulationReply hold_simulated_imu(const std::optional<SimulatedPose>& pose) = 0;
};

}  // namespace physiod::api
