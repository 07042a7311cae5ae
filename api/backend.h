// The interface api/ needs from the rest of physiod. The daemon implements it;
// tests implement it with fixed values. Calls come from the server's thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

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

// POST /api/v1/sessions: who climbs (the protocol's parameters are METHOD.md's defaults).
struct SessionStart {
  std::string athlete;                  // name, 1..200 bytes of UTF-8
  std::optional<double> age_years;      // 10..100; gives HRmax by seed eq. 5.1 when none is measured
  std::optional<double> mass_kg;        // 20..300; models per kg when given
  std::optional<double> hr_max_bpm;     // measured HRmax, 100..240
  // The starting client's clock ("client_utc", RFC 3339): the session's UTC when the
  // gateway's own clock is not synchronised (a board without a real-time clock).
  std::optional<std::chrono::system_clock::time_point> client_utc;
};

struct SessionView {
  std::int64_t id = 0;
  std::string state;                    // running, recovering, stopped, interrupted
  std::string started_utc;
  std::optional<std::string> ended_utc;
  std::string athlete;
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
};

// How a session request ended: ok, or the HTTP status and a message that says why.
enum class SessionOutcome { ok, created, bad_request, not_found, conflict };
struct SessionReply {
  SessionOutcome outcome = SessionOutcome::ok;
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
};

}  // namespace physiod::api
