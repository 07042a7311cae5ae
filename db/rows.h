// The plain rows of the session store, one struct per table; units in the member names.
// t_s is seconds on the session clock (from the session start); *_utc is ISO 8601 UTC
// text; seq is the pipeline's sequence number, strictly increasing over every item of a
// session (breaths, events, IMU chunks, snapshots, models share one counter).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace physiod::db {

enum class HrMaxSource { measured, age };
enum class SessionState { running, recovering, stopped, interrupted };
enum class BreathVerdict { kept, outlier, invalid };
enum class ModelOutput { vo2, vco2 };

// The spellings stored in the database (and the CHECK constraints of migration 2).
const char* to_text(HrMaxSource v);
const char* to_text(SessionState v);
const char* to_text(BreathVerdict v);
const char* to_text(ModelOutput v);

struct NewAthlete {
  std::string name;
  std::optional<double> age_years;
  std::optional<double> mass_kg;
  std::optional<double> hr_max_bpm;
  std::optional<HrMaxSource> hr_max_source;  // present when hr_max_bpm is
  std::optional<int> birth_year;
  std::string notes;
};

struct StoredAthlete {
  std::int64_t id = 0;
  NewAthlete athlete;
  std::string created_utc;
};

struct NewSession {
  std::optional<std::int64_t> athlete_id;
  std::string started_utc;
  std::string protocol_json = "{}";
  std::string calibration_json = "{}";
  std::string software_version;
  std::string notes;
  std::optional<bool> clock_synchronized;  // the wall clock at the start (started_utc); none: unknown
  // Whose clock started_utc is: "gateway", or "client" (the start request's client_utc,
  // taken when the gateway's clock was not synchronised); empty: unknown (older rows).
  std::string started_utc_source;
};

struct StoredSession {
  std::int64_t id = 0;
  NewSession session;
  std::optional<std::string> ended_utc;
  SessionState state = SessionState::running;
  std::int64_t last_seq = 0;
  std::optional<std::string> last_commit_utc;
  // The last commit of the session's rows (db/boot_clock.h): the session time (s) of its
  // newest row, and the boot and CLOCK_MONOTONIC (ns) it was made at. None before any.
  std::optional<double> last_t_s;
  std::optional<std::string> last_commit_boot_id;
  std::optional<std::int64_t> last_commit_monotonic_ns;
};

struct StoredBreath {
  std::int64_t session_id = 0;
  std::int64_t seq = 0;
  double t_s = 0.0;                    // receive time on the session clock
  std::optional<double> analyser_t_s;  // the analyser's own clock
  std::optional<double> vo2_ml_min;
  std::optional<double> vco2_ml_min;
  std::optional<double> hr_bpm;
  std::optional<double> rf_bpm;
  std::optional<double> vt_l;
  std::optional<double> ve_l_min;
  std::optional<double> rer;
  std::optional<double> feo2_pct;
  std::optional<double> feco2_pct;
  std::vector<std::string> flags;  // the named flags; none may contain a newline
  BreathVerdict verdict = BreathVerdict::kept;

  friend bool operator==(const StoredBreath&, const StoredBreath&) = default;
};

struct StoredEvent {
  std::int64_t session_id = 0;
  std::int64_t seq = 0;
  double t_s = 0.0;
  std::string event_class;  // phase, stride, cue, device, session, gap, ...
  std::string payload_json = "{}";

  friend bool operator==(const StoredEvent&, const StoredEvent&) = default;
};

struct StoredImuChunk {
  std::int64_t session_id = 0;
  std::int64_t seq = 0;
  double t_s = 0.0;  // the chunk's first sample
  std::uint16_t format_version = 0;
  std::uint32_t sample_count = 0;
  std::vector<std::uint8_t> blob;  // db/imu_chunk.h

  friend bool operator==(const StoredImuChunk&, const StoredImuChunk&) = default;
};

struct StoredSnapshot {
  std::int64_t session_id = 0;
  std::int64_t seq = 0;
  double t_s = 0.0;
  ModelOutput output = ModelOutput::vo2;
  std::string json;

  friend bool operator==(const StoredSnapshot&, const StoredSnapshot&) = default;
};

// StoredModel::kind of the model fitted on the whole session at its end.
inline constexpr const char* kWholeSessionModel = "whole_session";

struct StoredModel {
  std::int64_t session_id = 0;
  std::int64_t seq = 0;
  ModelOutput output = ModelOutput::vo2;
  std::string kind;  // e.g. whole_session, period, kinetics
  std::string json;
  std::string options_json = "{}";  // the `physio fit` options that reproduce it

  friend bool operator==(const StoredModel&, const StoredModel&) = default;
};

// The session's identification grid at its end: the session CSV (DESIGN.md contract) of
// the phase input and the outputs on the 1-s grid, which the whole-session models were
// fitted on (daemon/session/live_identification.h). One per session.
struct StoredGrid {
  std::int64_t session_id = 0;
  std::int64_t seq = 0;
  std::string csv;

  friend bool operator==(const StoredGrid&, const StoredGrid&) = default;
};

struct StoredCalibration {
  std::int64_t id = 0;
  std::string created_utc;
  std::string json;
  bool active = false;  // its sensor's active calibration (active_calibrations)
};

}  // namespace physiod::db
