// Migration 2 on a database written by the released 0.1.0 schema (migration 1 alone),
// with data in it: every row survives, rf_per_min becomes rf_bpm with its values.
#include <gtest/gtest.h>

#include "db/database.h"
#include "db/schema.h"
#include "db/session_reader.h"
#include "db/session_store.h"
#include "tests/support/temp_dir.h"

namespace physiod::db {
namespace {

using physiod::test::TempDir;

void exec_raw(sqlite3* db, const std::string& sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  const std::string msg = err ? err : "";
  sqlite3_free(err);
  ASSERT_EQ(rc, SQLITE_OK) << msg << " in " << sql;
}

// What physiod 0.1.0 left behind: schema_version 1 and the tables of migration 1, as its
// Database::migrate wrote them.
void write_0_1_0_database(const std::filesystem::path& path) {
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  exec_raw(raw, "PRAGMA journal_mode = WAL");
  exec_raw(raw,
           "CREATE TABLE schema_version (version INTEGER NOT NULL PRIMARY KEY, description TEXT NOT NULL, "
           "applied_utc TEXT NOT NULL)");
  ASSERT_EQ(migrations()[0].version, 1);
  exec_raw(raw, std::string(migrations()[0].sql));
  exec_raw(raw, "INSERT INTO schema_version VALUES (1, 'sessions, breaths and events', '2026-01-01T00:00:00Z')");
  exec_raw(raw,
           "INSERT INTO sessions (id, started_utc, ended_utc, athlete, age_years, mass_kg, hr_max_bpm, notes) VALUES "
           "(1, '2026-03-01T09:00:00Z', '2026-03-01T09:14:00Z', 'Ann', 31, 58.5, 188, 'first'),"
           "(2, '2026-03-02T09:00:00Z', NULL, 'Ann', 31, 58.5, 188, ''),"
           "(3, '2026-03-03T09:00:00Z', '2026-03-03T09:12:00Z', 'Bob', NULL, 80, NULL, ''),"
           "(4, '2026-03-04T09:00:00Z', '2026-03-04T09:12:00Z', '', NULL, NULL, NULL, 'anonymous')");
  // 40 breaths in session 1 (t_s out of insertion order for two of them), 5 in session 3.
  for (int i = 0; i < 40; ++i) {
    const double t = i == 10 ? 35.5 : i == 11 ? 30.5 : 3.0 * i + 0.5;
    exec_raw(raw, "INSERT INTO breaths VALUES (1, " + std::to_string(t) + ", " + std::to_string(300 + i) + ", " +
                      std::to_string(250 + i) + ", " + std::to_string(90 + i) + ", " + std::to_string(12.0 + 0.25 * i) +
                      ", 0.8, " + std::to_string(10 + i) + ", " + std::to_string(i % 4 == 0 ? 3 : 0) + ")");
  }
  for (int i = 0; i < 5; ++i)
    exec_raw(raw, "INSERT INTO breaths VALUES (3, " + std::to_string(i * 4.0) + ", 1000, 900, NULL, " +
                      std::to_string(20 + i) + ", NULL, NULL, 0)");
  exec_raw(raw,
           "INSERT INTO events VALUES (1, 0.0, 'phase', '{\"phase\":\"rest\"}'), (1, 150.0, 'cue', "
           "'{\"cue\":\"go_up\"}'), (3, 2.0, 'phase', '{}')");
  ASSERT_EQ(sqlite3_close(raw), SQLITE_OK);
}

std::int64_t count(const Database& d, const std::string& sql) {
  auto s = d.prepare(sql);
  EXPECT_TRUE(s.step());
  return s.column_int(0);
}

TEST(Migration, A010DatabaseWithDataKeepsEveryRowAndRfBpmHoldsTheOldValues) {
  TempDir dir;
  const auto path = dir / "010.db";
  write_0_1_0_database(path);

  const Database d = Database::open(path);
  EXPECT_EQ(d.report().found_schema_version, 1);
  EXPECT_EQ(d.report().schema_version, latest_schema_version());
  EXPECT_EQ(d.report().integrity, "ok");
  EXPECT_EQ(count(d, "SELECT count(*) FROM sessions"), 4);
  EXPECT_EQ(count(d, "SELECT count(*) FROM breaths"), 45);
  EXPECT_EQ(count(d, "SELECT count(*) FROM events"), 3);
  EXPECT_EQ(count(d, "SELECT count(*) FROM pragma_table_info('breaths') WHERE name = 'rf_per_min'"), 0);

  // Every old value in place, rf_bpm = the old rf_per_min.
  for (int i = 0; i < 40; ++i) {
    auto s = d.prepare(
        "SELECT rf_bpm, vo2_ml_min, vco2_ml_min, hr_bpm, vt_l, ve_l_min, flags_mask_0_1_0, flags "
        "FROM breaths WHERE session_id = 1 AND vo2_ml_min = ?");
    s.bind(1, 300.0 + i);
    ASSERT_TRUE(s.step()) << i;
    EXPECT_DOUBLE_EQ(s.column_double(0), 12.0 + 0.25 * i);
    EXPECT_DOUBLE_EQ(s.column_double(2), 250.0 + i);
    EXPECT_DOUBLE_EQ(s.column_double(3), 90.0 + i);
    EXPECT_DOUBLE_EQ(s.column_double(4), 0.8);
    EXPECT_DOUBLE_EQ(s.column_double(5), 10.0 + i);
    EXPECT_EQ(s.column_int(6), i % 4 == 0 ? 3 : 0);
    EXPECT_EQ(s.column_text(7), i % 4 == 0 ? "flags_0_1_0=3" : "");
  }
  EXPECT_EQ(count(d, "SELECT sum(rf_bpm) * 100 FROM breaths WHERE session_id = 3"), (20 + 21 + 22 + 23 + 24) * 100);

  // Migrated rows read back through the repository, in t_s order as seq.
  const auto breaths = read_breaths(d, 1, 0, 100);
  ASSERT_EQ(breaths.size(), 40u);
  for (std::size_t i = 0; i < breaths.size(); ++i) {
    EXPECT_EQ(breaths[i].seq, static_cast<std::int64_t>(i + 1));
    if (i > 0) {
      EXPECT_LT(breaths[i - 1].t_s, breaths[i].t_s);
    }
    EXPECT_EQ(breaths[i].verdict, BreathVerdict::kept);
  }
  const auto events = read_events(d, 1, 0, 10);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[1].event_class, "cue");
  EXPECT_EQ(events[1].payload_json, "{\"cue\":\"go_up\"}");

  // Sessions: state from ended_utc, athletes split out, last_seq from the migrated rows.
  const auto s1 = find_session(d, 1);
  ASSERT_TRUE(s1);
  EXPECT_EQ(s1->state, SessionState::stopped);
  EXPECT_EQ(s1->last_seq, 40);
  EXPECT_EQ(s1->session.notes, "first");
  EXPECT_EQ(find_session(d, 2)->state, SessionState::interrupted);
  ASSERT_TRUE(s1->session.athlete_id);
  EXPECT_EQ(find_session(d, 2)->session.athlete_id, s1->session.athlete_id);
  const auto ann = find_athlete(d, *s1->session.athlete_id);
  ASSERT_TRUE(ann);
  EXPECT_EQ(ann->athlete.name, "Ann");
  EXPECT_EQ(ann->athlete.mass_kg, 58.5);
  EXPECT_EQ(ann->athlete.hr_max_bpm, 188.0);
  EXPECT_EQ(ann->athlete.hr_max_source, HrMaxSource::measured);
  const auto bob = find_athletes_by_name(d, "Bob");
  ASSERT_EQ(bob.size(), 1u);
  EXPECT_FALSE(bob[0].athlete.hr_max_source);
  EXPECT_FALSE(find_session(d, 4)->session.athlete_id);
  EXPECT_EQ(count(d, "SELECT count(*) FROM athletes"), 2);
}

TEST(Migration, ReopeningAMigratedDatabaseChangesNothing) {
  TempDir dir;
  const auto path = dir / "010.db";
  write_0_1_0_database(path);
  { Database::open(path); }
  const Database d = Database::open(path);
  EXPECT_EQ(d.report().found_schema_version, latest_schema_version());
  EXPECT_EQ(count(d, "SELECT count(*) FROM breaths"), 45);
  EXPECT_EQ(count(d, "SELECT count(*) FROM athletes"), 2);
}

TEST(Migration, QuickCheckIsSelectableAtOpenAndAfterwards) {
  TempDir dir;
  Database d = Database::open(dir / "q.db", OpenOptions{CheckKind::none, Synchronous::full, ""});
  EXPECT_EQ(d.report().integrity, "not checked");
  EXPECT_EQ(check_integrity(d, CheckKind::quick), "ok");
  EXPECT_EQ(check_integrity(d, CheckKind::integrity), "ok");
  auto s = d.prepare("PRAGMA synchronous");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.column_int(0), 2) << "FULL is 2 (https://sqlite.org/pragma.html#pragma_synchronous)";
}

}  // namespace
}  // namespace physiod::db
