// Schema migrations of the session store.
#include "db/schema.h"

#include <array>

namespace physiod::db {
namespace {

// Times: t_s is seconds from session start; *_utc columns are ISO 8601 UTC text.
constexpr std::array kMigrations{
    Migration{1, "sessions, breaths and events",
              R"sql(
CREATE TABLE sessions (
  id               INTEGER PRIMARY KEY,
  started_utc      TEXT NOT NULL,
  ended_utc        TEXT,
  athlete          TEXT NOT NULL DEFAULT '',
  age_years        REAL,
  mass_kg          REAL,
  hr_max_bpm       REAL,
  notes            TEXT NOT NULL DEFAULT ''
);
CREATE TABLE breaths (
  session_id       INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  t_s              REAL NOT NULL,
  vo2_ml_min       REAL,
  vco2_ml_min      REAL,
  hr_bpm           REAL,
  rf_per_min       REAL,
  vt_l             REAL,
  ve_l_min         REAL,
  flags            INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX breaths_by_session ON breaths(session_id, t_s);
CREATE TABLE events (
  session_id       INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  t_s              REAL NOT NULL,
  class            TEXT NOT NULL,
  payload_json     TEXT NOT NULL DEFAULT '{}'
);
CREATE INDEX events_by_session ON events(session_id, t_s);
)sql"},
};

}  // namespace

std::span<const Migration> migrations() { return kMigrations; }

int latest_schema_version() { return kMigrations.back().version; }

}  // namespace physiod::db
