// Athletes as the REST API sees them (GET/POST /api/v1/athletes, GET/PUT/DELETE
// /api/v1/athletes/{id}, GET .../export) over the daemon's own connection, on the server's
// thread. Their data is health data: the coach can hand all of it over (export) or erase
// it (a delete with cascade: every session of theirs, raw IMU included, overwritten in
// the file, db/session_store.h).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "api/backend.h"
#include "db/database.h"
#include "db/rows.h"

namespace physiod::daemon::records {

// The fields as the store keeps them: a given HRmax is a measured one.
db::NewAthlete new_athlete(const api::AthleteFields& fields);

class AthleteRecords {
 public:
  // `session_view` gives a stored session as GET /api/v1/sessions/{id} shows it (the
  // export carries each session's summary).
  using SessionView = std::function<std::optional<api::SessionView>(std::int64_t)>;
  AthleteRecords(db::Database& database, SessionView session_view);

  std::vector<api::AthleteView> list() const;
  api::AthleteReply create(const api::AthleteFields& fields);
  api::AthleteReply get(std::int64_t id) const;
  // PUT: the fields replace the stored ones (a field left out is cleared).
  api::AthleteReply update(std::int64_t id, const api::AthleteFields& fields);
  api::AthleteReply remove(std::int64_t id, bool cascade);
  // {"format": "physiod-athlete-export", "version": 1, "exported_utc", "athlete",
  //  "sessions": [{"session", "breaths", "events", "snapshots", "models", "grid_csv",
  //  "imu"}]}: every stored row of theirs but the raw IMU samples, which are counted
  // ("imu": {"chunks", "samples"}).
  api::ExportReply export_all(std::int64_t id) const;

 private:
  std::optional<api::AthleteView> view(std::int64_t id) const;

  db::Database& database_;
  SessionView session_view_;
};

}  // namespace physiod::daemon::records
