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
    // Migration 2: what a stair session holds (issue 14, section 3). ALTER TABLE only, so
    // that a 0.1.0 database keeps every row in place (https://sqlite.org/lang_altertable.html:
    // ADD COLUMN and RENAME COLUMN do not rewrite the table). Sequence numbers (seq) are the
    // pipeline's, strictly increasing over every item of a session; rows migrated from 0.1.0
    // get their order within the session (by t_s) as seq.
    Migration{2, "athletes, session state, breath seq/verdict, raw IMU chunks, models, calibrations",
              R"sql(
CREATE TABLE athletes (
  id               INTEGER PRIMARY KEY,
  name             TEXT NOT NULL,
  age_years        REAL,
  mass_kg          REAL,
  hr_max_bpm       REAL,
  hr_max_source    TEXT CHECK (hr_max_source IN ('measured', 'age')),
  created_utc      TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')),
  CHECK ((hr_max_bpm IS NULL) = (hr_max_source IS NULL))
);
CREATE INDEX athletes_by_name ON athletes(name);

ALTER TABLE sessions ADD COLUMN athlete_id INTEGER REFERENCES athletes(id);
ALTER TABLE sessions ADD COLUMN state TEXT NOT NULL DEFAULT 'stopped'
  CHECK (state IN ('running', 'recovering', 'stopped', 'interrupted'));
ALTER TABLE sessions ADD COLUMN protocol_json TEXT NOT NULL DEFAULT '{}';
ALTER TABLE sessions ADD COLUMN calibration_json TEXT NOT NULL DEFAULT '{}';
ALTER TABLE sessions ADD COLUMN software_version TEXT NOT NULL DEFAULT '';
ALTER TABLE sessions ADD COLUMN last_seq INTEGER NOT NULL DEFAULT 0;
ALTER TABLE sessions ADD COLUMN last_commit_utc TEXT;
-- One live session at a time: every live row indexes the same value (1), so a second one
-- breaks the uniqueness (partial index, https://sqlite.org/partialindex.html).
CREATE UNIQUE INDEX sessions_one_live ON sessions((state IN ('running', 'recovering')))
  WHERE state IN ('running', 'recovering');
-- A 0.1.0 session without an end never finished.
UPDATE sessions SET state = 'interrupted' WHERE ended_utc IS NULL;
-- 0.1.0 kept the athlete inline: one athlete per distinct (name, age, mass, HRmax).
INSERT INTO athletes (name, age_years, mass_kg, hr_max_bpm, hr_max_source)
  SELECT DISTINCT athlete, age_years, mass_kg, hr_max_bpm,
         CASE WHEN hr_max_bpm IS NULL THEN NULL ELSE 'measured' END
  FROM sessions WHERE athlete <> '';
UPDATE sessions SET athlete_id = (
  SELECT a.id FROM athletes a WHERE a.name = sessions.athlete
    AND a.age_years IS sessions.age_years AND a.mass_kg IS sessions.mass_kg
    AND a.hr_max_bpm IS sessions.hr_max_bpm)
  WHERE athlete <> '';

-- The rest of the tree spells breathing frequency rf_bpm (breaths/min).
ALTER TABLE breaths RENAME COLUMN rf_per_min TO rf_bpm;
-- 0.1.0 had an integer flag mask; flags are now the named flags, one per line.
ALTER TABLE breaths RENAME COLUMN flags TO flags_mask_0_1_0;
ALTER TABLE breaths ADD COLUMN flags TEXT NOT NULL DEFAULT '';
UPDATE breaths SET flags = 'flags_0_1_0=' || flags_mask_0_1_0 WHERE flags_mask_0_1_0 <> 0;
ALTER TABLE breaths ADD COLUMN seq INTEGER;
ALTER TABLE breaths ADD COLUMN analyser_t_s REAL;
ALTER TABLE breaths ADD COLUMN rer REAL;
ALTER TABLE breaths ADD COLUMN feo2_pct REAL;
ALTER TABLE breaths ADD COLUMN feco2_pct REAL;
ALTER TABLE breaths ADD COLUMN verdict TEXT NOT NULL DEFAULT 'kept'
  CHECK (verdict IN ('kept', 'outlier', 'invalid'));
UPDATE breaths SET seq = o.n FROM (
  SELECT rowid AS r, row_number() OVER (PARTITION BY session_id ORDER BY t_s, rowid) AS n FROM breaths) AS o
  WHERE breaths.rowid = o.r;
CREATE UNIQUE INDEX breaths_by_session_seq ON breaths(session_id, seq);

ALTER TABLE events ADD COLUMN seq INTEGER;
UPDATE events SET seq = o.n FROM (
  SELECT rowid AS r, row_number() OVER (PARTITION BY session_id ORDER BY t_s, rowid) AS n FROM events) AS o
  WHERE events.rowid = o.r;
CREATE UNIQUE INDEX events_by_session_seq ON events(session_id, seq);

UPDATE sessions SET last_seq = max(
  coalesce((SELECT max(seq) FROM breaths b WHERE b.session_id = sessions.id), 0),
  coalesce((SELECT max(seq) FROM events e WHERE e.session_id = sessions.id), 0));

-- Raw IMU, one row per second of session: blob in the layout of db/imu_chunk.h.
CREATE TABLE imu_chunks (
  session_id       INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  seq              INTEGER NOT NULL,
  t_s              REAL NOT NULL,
  format_version   INTEGER NOT NULL,
  sample_count     INTEGER NOT NULL,
  blob             BLOB NOT NULL
);
CREATE UNIQUE INDEX imu_chunks_by_session_seq ON imu_chunks(session_id, seq);

CREATE TABLE model_snapshots (
  session_id       INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  seq              INTEGER NOT NULL,
  t_s              REAL NOT NULL,
  output           TEXT NOT NULL CHECK (output IN ('vo2', 'vco2')),
  json             TEXT NOT NULL
);
CREATE UNIQUE INDEX model_snapshots_by_session_seq ON model_snapshots(session_id, seq);

CREATE TABLE models (
  id               INTEGER PRIMARY KEY,
  session_id       INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  seq              INTEGER NOT NULL,
  output           TEXT NOT NULL CHECK (output IN ('vo2', 'vco2')),
  kind             TEXT NOT NULL,
  json             TEXT NOT NULL,
  options_json     TEXT NOT NULL DEFAULT '{}'
);
CREATE UNIQUE INDEX models_by_session_seq ON models(session_id, seq);

CREATE TABLE calibrations (
  id               INTEGER PRIMARY KEY,
  created_utc      TEXT NOT NULL,
  json             TEXT NOT NULL
);
)sql"},
    // Migration 3: resuming a session after an unclean stop (issue 14). Each commit stamps
    // the session with the session time of its newest row and the boot and CLOCK_MONOTONIC
    // of the commit (db/boot_clock.h), so that a restart of the same boot knows how long
    // the session went without a daemon.
    Migration{3, "the session's last commit: session time, boot id, monotonic clock",
              R"sql(
ALTER TABLE sessions ADD COLUMN last_t_s REAL;
ALTER TABLE sessions ADD COLUMN last_commit_boot_id TEXT;
ALTER TABLE sessions ADD COLUMN last_commit_monotonic_ns INTEGER;
)sql"},
    // Migration 4: whether the gateway's clock was synchronised when the session started
    // (a board without a real-time clock starts at the last saved time): NULL when unknown.
    Migration{4, "the session's clock_synchronized flag",
              R"sql(
ALTER TABLE sessions ADD COLUMN clock_synchronized INTEGER CHECK (clock_synchronized IN (0, 1));
)sql"},
    // Migration 5: whose clock started_utc was read from: the gateway's, or (the gateway's
    // not synchronised) the client's that started the session. NULL for older sessions.
    Migration{5, "the session's started_utc_source",
              R"sql(
ALTER TABLE sessions ADD COLUMN started_utc_source TEXT CHECK (started_utc_source IN ('gateway', 'client'));
)sql"},
    // Migration 6: the athlete as the REST API keeps it (issue 15): a birth year (an age
    // goes stale, a birth year does not) and the coach's notes, NULL / '' for older rows;
    // and the session's identification grid (the session CSV its whole-session models were
    // fitted on), stored at the session's end beside the models.
    Migration{6, "the athlete's birth_year and notes; the session's identification grid",
              R"sql(
ALTER TABLE athletes ADD COLUMN birth_year INTEGER CHECK (birth_year BETWEEN 1900 AND 2100);
ALTER TABLE athletes ADD COLUMN notes TEXT NOT NULL DEFAULT '';
CREATE TABLE session_grids (
  session_id       INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  seq              INTEGER NOT NULL,
  csv              TEXT NOT NULL
);
CREATE UNIQUE INDEX session_grids_by_session ON session_grids(session_id);
)sql"},
    // Migration 7: the active calibration of each sensor (issue 15: a coach makes a stored
    // calibration the one sessions use). Until now a session took the newest stored one of
    // each sensor; that one becomes the active one, so an upgraded gateway calibrates as before.
    Migration{7, "the active calibration of each sensor",
              R"sql(
CREATE TABLE active_calibrations (
  sensor           TEXT NOT NULL PRIMARY KEY,
  calibration_id   INTEGER NOT NULL REFERENCES calibrations(id),
  activated_utc    TEXT NOT NULL
);
INSERT INTO active_calibrations (sensor, calibration_id, activated_utc)
  SELECT json_extract(json, '$.sensor'), max(id), strftime('%Y-%m-%dT%H:%M:%SZ', 'now')
  FROM calibrations WHERE json_valid(json) AND json_extract(json, '$.sensor') IN ('accel', 'mag')
  GROUP BY json_extract(json, '$.sensor');
)sql"},
};

}  // namespace

std::span<const Migration> migrations() { return kMigrations; }

int latest_schema_version() { return kMigrations.back().version; }

}  // namespace physiod::db
