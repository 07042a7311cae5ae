// Repository functions: athletes, sessions and their state, sequence numbers, paged
// reads, retention, calibrations.
#include "db/session_store.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "db/appender.h"
#include "db/boot_clock.h"
#include "db/imu_chunk.h"
#include "db/session_reader.h"
#include "tests/support/temp_dir.h"

namespace physiod::db {
namespace {

using physiod::test::TempDir;
using namespace std::chrono_literals;

NewSession a_session(std::optional<std::int64_t> athlete = std::nullopt) {
  NewSession s;
  s.athlete_id = athlete;
  s.started_utc = "2026-12-17T08:00:00Z";
  s.protocol_json = R"({"duration_s":720})";
  s.calibration_json = R"({"id":1})";
  s.software_version = "0.2.0";
  return s;
}

TEST(SessionStore, AthleteRoundTripsAndNeedsANameAndAConsistentHrMax) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto id = create_athlete(d, {"Ann", 31.0, 58.5, 189.0, HrMaxSource::age});
  const auto a = find_athlete(d, id);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->athlete.name, "Ann");
  EXPECT_EQ(a->athlete.age_years, 31.0);
  EXPECT_EQ(a->athlete.hr_max_source, HrMaxSource::age);
  EXPECT_FALSE(a->created_utc.empty());
  EXPECT_FALSE(find_athlete(d, id + 1));
  EXPECT_THROW(create_athlete(d, {"", 31.0, 58.5, std::nullopt, std::nullopt}), DbError);
  EXPECT_THROW(create_athlete(d, {"Bob", 31.0, 58.5, 190.0, std::nullopt}), DbError);
  EXPECT_THROW(d.exec("INSERT INTO athletes (name, hr_max_source) VALUES ('Eve', 'age')"), DbError);
}

TEST(SessionStore, SessionsAreListedNewestFirstInPagesWithFilters) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto ann = create_athlete(d, {"Ann", 30.0, {}, {}, {}}), bob = create_athlete(d, {"Bob", 40.0, {}, {}, {}});
  // Five sessions, one running at a time: Ann, Bob, Ann, Bob, Ann, a day apart; the third
  // dated by a client clock behind the others (ids, not dates, order the list).
  const char* started[] = {"2026-12-10T08:00:00Z", "2026-12-11T08:00:00Z", "2026-12-01T08:00:00Z",
                           "2026-12-13T08:00:00Z", "2026-12-14T08:00:00Z"};
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 5; ++i) {
    NewSession s = a_session(i % 2 == 0 ? ann : bob);
    s.started_utc = started[i];
    ids.push_back(create_session(d, s));
    set_session_state(d, ids.back(), SessionState::stopped, "2026-12-14T09:00:00Z");
  }
  const auto list = [&](SessionListQuery q) { return list_session_ids(d, q); };
  EXPECT_EQ(list({}), (std::vector<std::int64_t>{ids[4], ids[3], ids[2], ids[1], ids[0]}));
  // Pages of two, each from the last id of the one before.
  EXPECT_EQ(list({2, {}, {}, {}, {}}), (std::vector<std::int64_t>{ids[4], ids[3]}));
  EXPECT_EQ(list({2, ids[3], {}, {}, {}}), (std::vector<std::int64_t>{ids[2], ids[1]}));
  EXPECT_EQ(list({2, ids[1], {}, {}, {}}), (std::vector<std::int64_t>{ids[0]}));
  EXPECT_TRUE(list({2, ids[0], {}, {}, {}}).empty());
  EXPECT_EQ(list({20, {}, "Bob", {}, {}}), (std::vector<std::int64_t>{ids[3], ids[1]}));
  EXPECT_TRUE(list({20, {}, "bob", {}, {}}).empty());  // the name exactly
  // [from, to): the 11th included, the 14th excluded.
  EXPECT_EQ(list({20, {}, {}, "2026-12-11T08:00:00Z", "2026-12-14T08:00:00Z"}),
            (std::vector<std::int64_t>{ids[3], ids[1]}));
  EXPECT_EQ(list({20, {}, "Ann", "2026-12-05T00:00:00Z", {}}), (std::vector<std::int64_t>{ids[4], ids[0]}));
}

TEST(SessionStore, ASecondRunningSessionIsRefusedNamingTheRunningOne) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto first = create_session(d, a_session(create_athlete(d, {"Ann", {}, {}, {}, {}})));
  try {
    create_session(d, a_session());
    FAIL() << "a second running session was accepted";
  } catch (const SessionConflict& e) {
    EXPECT_EQ(e.running_session_id(), first);
    EXPECT_NE(std::string(e.what()).find("session " + std::to_string(first)), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("is running"), std::string::npos) << e.what();
  }
  set_session_state(d, first, SessionState::recovering);
  EXPECT_THROW(create_session(d, a_session()), SessionConflict);
  // The schema refuses it too, whatever the code does.
  EXPECT_THROW(d.exec("INSERT INTO sessions (started_utc, state) VALUES ('x', 'running')"), DbError);
  set_session_state(d, first, SessionState::stopped, "2026-12-17T08:14:00Z");
  const auto second = create_session(d, a_session());
  EXPECT_EQ(find_live_session(d)->id, second);
  const auto s = find_session(d, first);
  EXPECT_EQ(s->state, SessionState::stopped);
  EXPECT_EQ(s->ended_utc, "2026-12-17T08:14:00Z");
  EXPECT_EQ(s->session.protocol_json, R"({"duration_s":720})");
  EXPECT_EQ(s->session.software_version, "0.2.0");
  EXPECT_THROW(set_session_state(d, 999, SessionState::stopped), DbError);
  set_session_state(d, first, SessionState::stopped);  // the same state again: no change
  try {
    set_session_state(d, first, SessionState::running);
    FAIL() << "a stopped session became running";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("is stopped and cannot become running"), std::string::npos) << e.what();
  }
}

TEST(SessionStore, LiveSessionsAreMarkedInterrupted) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto id = create_session(d, a_session());
  EXPECT_EQ(mark_live_sessions_interrupted(d, "2026-12-17T09:00:00Z"), 1);
  EXPECT_EQ(find_session(d, id)->state, SessionState::interrupted);
  EXPECT_EQ(find_session(d, id)->ended_utc, "2026-12-17T09:00:00Z");
  EXPECT_FALSE(find_live_session(d));
  EXPECT_EQ(mark_live_sessions_interrupted(d, "2026-12-17T09:00:00Z"), 0);
}

TEST(SessionStore, AppendedRowsReadBackInPagesWithTheLastSeq) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto id = create_session(d, a_session());
  std::vector<StoredBreath> breaths;
  {
    Appender app(d);
    d.exec("BEGIN");
    for (int i = 1; i <= 25; ++i) {
      StoredBreath b;
      b.session_id = id;
      b.seq = 2 * i;
      b.t_s = 3.0 * i;
      b.analyser_t_s = 3.0 * i - 0.2;
      b.vo2_ml_min = 1000.0 + i;
      b.rf_bpm = 20.0;
      b.rer = 0.9;
      if (i == 7) {
        b.flags = {"hr_bpm 312 outside 25..250", "rer 1.9 outside 0.6..1.6"};
        b.verdict = BreathVerdict::outlier;
      }
      app.append(b);
      breaths.push_back(b);
      app.append(StoredEvent{id, 2 * i + 1, 3.0 * i, "phase", R"({"phase":"ascending"})"});
    }
    d.exec("COMMIT");
  }
  EXPECT_EQ(last_committed_seq(d, id), 51);
  std::vector<StoredBreath> got;
  for_each_breath(
      d, id, [&](const StoredBreath& b) { got.push_back(b); }, 4);
  EXPECT_EQ(got, breaths);
  int events = 0;
  for_each_event(
      d, id, [&](const StoredEvent& e) { events += e.event_class == "phase"; }, 7);
  EXPECT_EQ(events, 25);
  EXPECT_EQ(read_breaths(d, id, 40, 100).size(), 5u);  // seq 42..50
  EXPECT_TRUE(read_breaths(d, id + 1, 0, 100).empty());
}

// The creation and each commit stamp the session with its newest row's session time and this boot's id
// and monotonic clock (what a restart decides a resume on); a model, which has no time of
// its own, leaves the time as it was.
TEST(SessionStore, TheLastCommitIsStampedWithItsSessionTimeAndBootClock) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const std::int64_t before_ns = boot_monotonic_ns();
  const auto id = create_session(d, a_session());
  EXPECT_EQ(find_session(d, id)->last_t_s, 0.0);  // the creation is the first commit, at session time 0
  EXPECT_GE(find_session(d, id)->last_commit_monotonic_ns.value_or(0), before_ns);
  {
    Appender app(d);
    d.exec("BEGIN");
    app.append(StoredEvent{id, 1, 40.5, "phase", "{}"});
    app.append(StoredEvent{id, 2, 12.0, "device", "{}"});  // an older time: no step back
    app.append(StoredModel{id, 3, ModelOutput::vo2, "whole_session", "{}", "{}"});
    d.exec("COMMIT");
  }
  const StoredSession s = *find_session(d, id);
  ASSERT_TRUE(s.last_t_s);
  EXPECT_DOUBLE_EQ(*s.last_t_s, 40.5);
  EXPECT_EQ(s.last_seq, 3);
  ASSERT_TRUE(s.last_commit_boot_id);
  EXPECT_EQ(*s.last_commit_boot_id, boot_id());
  EXPECT_EQ(boot_id().size(), 36u);  // a UUID, as the kernel prints it
  ASSERT_TRUE(s.last_commit_monotonic_ns);
  EXPECT_GE(*s.last_commit_monotonic_ns, before_ns);
  EXPECT_LE(*s.last_commit_monotonic_ns, boot_monotonic_ns());
}

TEST(SessionStore, ABadFlagIsAClearError) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto id = create_session(d, a_session());
  Appender app(d);
  StoredBreath b;
  b.session_id = id;
  b.seq = 1;
  b.flags = {"two\nlines"};
  try {
    app.append(b);
    FAIL();
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("one non-empty line"), std::string::npos) << e.what();
  }
}

TEST(SessionStore, RetentionDeletesOldRawImuOnlyAndKeepsBreathsEventsAndModels) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  NewSession old_one = a_session();
  old_one.started_utc = "2026-11-01T08:00:00Z";
  const auto old_id = create_session(d, old_one);
  set_session_state(d, old_id, SessionState::stopped, "2026-11-01T08:14:00Z");
  const auto new_id = create_session(d, a_session());
  ImuChunk chunk;
  chunk.samples.resize(3);
  const auto blob = encode_imu_chunk(chunk);
  Appender app(d);
  for (const auto id : {old_id, new_id}) {
    for (int i = 1; i <= 4; ++i) app.append(StoredImuChunk{id, i, i - 1.0, kImuChunkFormatVersion, 3, blob});
    StoredBreath breath;
    breath.session_id = id;
    breath.seq = 10;
    breath.t_s = 1.0;
    app.append(breath);
    app.append(StoredEvent{id, 11, 1.0, "cue", "{}"});
    app.append(StoredModel{id, 12, ModelOutput::vo2, "whole_session", "{}", "{}"});
  }
  // 30 days kept; "now" is 2026-12-17, so the session of 2026-11-01 is past it.
  const auto now = std::chrono::sys_days{std::chrono::year{2026} / 12 / 17} + 9h;
  EXPECT_EQ(delete_imu_chunks_older_than(d, std::chrono::days{30}, now), 4);
  EXPECT_TRUE(read_imu_chunks(d, old_id, 0, 10).empty());
  EXPECT_EQ(read_imu_chunks(d, new_id, 0, 10).size(), 4u);
  EXPECT_EQ(read_breaths(d, old_id, 0, 10).size(), 1u);
  EXPECT_EQ(read_events(d, old_id, 0, 10).size(), 1u);
  EXPECT_EQ(read_models(d, old_id, 0, 10).size(), 1u);
  // The running session is never touched, however old.
  EXPECT_EQ(delete_imu_chunks_older_than(d, std::chrono::days{0}, now + std::chrono::days{365}), 0);
}

TEST(SessionStore, EachSensorHasTheActiveCalibrationMadeActiveLast) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  EXPECT_FALSE(active_calibration(d, "accel"));
  const auto old = add_calibration(d, "2026-12-01T08:00:00Z", R"({"sensor":"accel","o":[0,0,0]})");
  const auto accel = add_calibration(d, "2026-12-17T08:00:00Z", R"({"sensor":"accel","o":[1,2,3]})");
  const auto mag = add_calibration(d, "2026-12-17T09:00:00Z", R"({"sensor":"mag","o":[4,5,6]})");
  const auto broken = add_calibration(d, "2026-12-17T10:00:00Z", "not JSON");
  EXPECT_FALSE(active_calibration(d, "accel")) << "stored is not active";
  EXPECT_TRUE(activate_calibration(d, accel, "2026-12-17T11:00:00Z"));
  EXPECT_TRUE(activate_calibration(d, mag, "2026-12-17T11:00:00Z"));
  EXPECT_FALSE(activate_calibration(d, broken, "2026-12-17T11:00:00Z")) << "names no sensor";
  EXPECT_FALSE(activate_calibration(d, 999, "2026-12-17T11:00:00Z")) << "no such calibration";
  auto c = active_calibration(d, "accel");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->id, accel);
  EXPECT_TRUE(c->active);
  EXPECT_EQ(c->json, R"({"sensor":"accel","o":[1,2,3]})");
  ASSERT_TRUE(active_calibration(d, "mag"));
  EXPECT_EQ(active_calibration(d, "mag")->id, mag);
  EXPECT_FALSE(active_calibration(d, "gyro"));
  // Back to the older one: one active per sensor, the other sensor's untouched.
  EXPECT_TRUE(activate_calibration(d, old, "2026-12-17T12:00:00Z"));
  EXPECT_EQ(active_calibration(d, "accel")->id, old);
  EXPECT_EQ(active_calibration(d, "mag")->id, mag);
  const std::vector<StoredCalibration> all = list_calibrations(d);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].id, broken) << "newest first";
  int active = 0;
  for (const StoredCalibration& s : all) active += s.active;
  EXPECT_EQ(active, 2);
  ASSERT_TRUE(find_calibration(d, accel));
  EXPECT_FALSE(find_calibration(d, accel)->active);
  EXPECT_FALSE(find_calibration(d, 999));
}

TEST(SessionStore, APagedReadDoesNotPinTheWalBetweenPages) {
  TempDir dir;
  const auto path = dir / "s.db";
  Database d = Database::open(path);
  const auto id = create_session(d, a_session());
  {
    Appender app(d);
    for (int i = 1; i <= 10; ++i) app.append(StoredEvent{id, i, 1.0 * i, "phase", "{}"});
  }
  Database other = Database::open(path);
  int pages_checkpointed = 0;
  int seen = 0;
  for_each_event(
      d, id,
      [&](const StoredEvent& e) {
        ++seen;
        if (e.seq <= 10 && e.seq % 2 == 0) {  // once per 2-row page of the first ten rows
          int log = -1;
          int done = -1;
          other.exec("INSERT INTO events (session_id, seq, t_s, class) VALUES (" + std::to_string(id) + ", " +
                     std::to_string(100 + e.seq) + ", 0, 'x')");
          ASSERT_EQ(sqlite3_wal_checkpoint_v2(other.handle(), nullptr, SQLITE_CHECKPOINT_TRUNCATE, &log, &done),
                    SQLITE_OK)
              << sqlite3_errmsg(other.handle());
          EXPECT_EQ(std::filesystem::file_size(path.string() + "-wal"), 0u);
          ++pages_checkpointed;
        }
      },
      2);
  EXPECT_EQ(pages_checkpointed, 5);
  EXPECT_EQ(seen, 15);  // the rows inserted meanwhile (seq 102..110) are read too
  EXPECT_THROW(for_each_event(
                   d, id, [](const StoredEvent&) {}, 0),
               DbError);
}

TEST(SessionStore, AnImuBlobThatDoesNotMatchItsRowIsRefused) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto id = create_session(d, a_session());
  ImuChunk chunk;
  chunk.samples.resize(3);
  Appender app(d);
  try {
    app.append(StoredImuChunk{id, 1, 0.0, kImuChunkFormatVersion, 4, encode_imu_chunk(chunk)});
    FAIL();
  } catch (const DbError& e) {
    EXPECT_EQ(e.sqlite_code(), SQLITE_MISMATCH);
    EXPECT_NE(std::string(e.what()).find("the row says format 1 with 4 samples"), std::string::npos) << e.what();
  }
  EXPECT_THROW(app.append(StoredImuChunk{id, 2, 0.0, kImuChunkFormatVersion, 0, {1, 2, 3}}), DbError);
}

TEST(SessionStore, AnAthleteIsUpdatedListedAndKeepsBirthYearAndNotes) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  NewAthlete ann{"Ann", {}, 58.5, {}, {}, 1994, "left knee: old ACL repair"};
  const auto id = create_athlete(d, ann);
  const auto bob = create_athlete(d, {"Bob", 40.0, {}, 185.0, HrMaxSource::measured});
  ann.mass_kg = 60.0;
  ann.notes = "";
  ASSERT_TRUE(update_athlete(d, id, ann));
  EXPECT_FALSE(update_athlete(d, bob + 1, ann));
  const std::vector<StoredAthlete> all = list_athletes(d);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].id, id);
  EXPECT_EQ(all[0].athlete.birth_year, 1994);
  EXPECT_EQ(all[0].athlete.mass_kg, 60.0);
  EXPECT_EQ(all[0].athlete.notes, "");
  EXPECT_EQ(all[1].athlete.hr_max_bpm, 185.0);
  EXPECT_FALSE(all[1].athlete.birth_year);
  EXPECT_THROW(update_athlete(d, id, {"", {}, {}, {}, {}}), DbError);
  EXPECT_THROW(d.exec("UPDATE athletes SET birth_year = 1850"), DbError);
}

// The erasure of one athlete's health data: every row of theirs, raw IMU included, goes,
// and nothing of it stays readable in the database file or its WAL.
TEST(SessionStore, AnAthleteIsErasedWithEverySessionRowOnlyWithCascadeAndNeverWhileLive) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  constexpr std::string_view kSecret = "felt-dizzy-7f3a9c";  // a marker's text, searched for in the file
  const auto ann = create_athlete(d, {"Ann", 30.0, {}, {}, {}});
  const auto bob = create_athlete(d, {"Bob", 40.0, {}, {}, {}});
  const auto s1 = create_session(d, a_session(ann));
  {
    Appender app(d);
    d.exec("BEGIN");
    StoredBreath b;
    b.session_id = s1;
    b.seq = 1;
    b.t_s = 3.0;
    b.vo2_ml_min = 1234.0;
    app.append(b);
    app.append(StoredEvent{s1, 2, 4.0, "marker", "{\"text\":\"" + std::string(kSecret) + "\"}"});
    ImuChunk c;
    c.samples.resize(10);
    app.append(StoredImuChunk{s1, 3, 0.0, kImuChunkFormatVersion, 10, encode_imu_chunk(c)});
    app.append(StoredModel{s1, 4, ModelOutput::vo2, "whole_session", "{}", "{}"});
    d.exec("COMMIT");
  }
  EXPECT_EQ(delete_athlete(d, ann, true), DeleteOutcome::live);  // running
  set_session_state(d, s1, SessionState::stopped, "2026-12-17T08:14:00Z");
  const auto s2 = create_session(d, a_session(bob));
  set_session_state(d, s2, SessionState::stopped, "2026-12-17T09:14:00Z");
  EXPECT_EQ(delete_athlete(d, ann, false), DeleteOutcome::has_sessions);
  ASSERT_TRUE(find_session(d, s1));
  EXPECT_EQ(delete_athlete(d, ann, true), DeleteOutcome::deleted);
  EXPECT_EQ(delete_athlete(d, ann, true), DeleteOutcome::not_found);
  EXPECT_FALSE(find_athlete(d, ann));
  EXPECT_FALSE(find_session(d, s1));
  for (const char* table : {"breaths", "events", "imu_chunks", "models", "model_snapshots"}) {
    auto q = d.prepare(std::string("SELECT count(*) FROM ") + table + " WHERE session_id = ?");
    q.bind(1, s1);
    ASSERT_TRUE(q.step());
    EXPECT_EQ(q.column_int(0), 0) << table;
  }
  EXPECT_TRUE(find_session(d, s2));  // Bob's untouched
  EXPECT_EQ(delete_athlete(d, bob, false), DeleteOutcome::has_sessions);
  // No copy in the file's free pages nor in the WAL.
  for (const char* suffix : {"", "-wal"}) {
    const std::filesystem::path f = (dir / "s.db").string() + suffix;
    if (!std::filesystem::exists(f)) continue;
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(bytes.find(kSecret), std::string::npos) << f;
  }
}

TEST(SessionStore, ASessionIsDeletedWithItsRowsButNotWhileLive) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto ann = create_athlete(d, {"Ann", 30.0, {}, {}, {}});
  const auto s = create_session(d, a_session(ann));
  EXPECT_EQ(delete_session(d, s), DeleteOutcome::live);
  set_session_state(d, s, SessionState::recovering);
  EXPECT_EQ(delete_session(d, s), DeleteOutcome::live);
  set_session_state(d, s, SessionState::stopped, "2026-12-17T08:14:00Z");
  ASSERT_TRUE(append_finished_session_event(d, s, 5.0, "marker", "{}"));
  EXPECT_EQ(delete_session(d, s), DeleteOutcome::deleted);
  EXPECT_EQ(delete_session(d, s), DeleteOutcome::not_found);
  EXPECT_TRUE(find_athlete(d, ann));  // the athlete stays
}

TEST(SessionStore, AnEventAddedToAFinishedSessionTakesItsNextSeq) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto s = create_session(d, a_session());
  EXPECT_FALSE(append_finished_session_event(d, s, 1.0, "marker", "{}"));  // live: the pipeline's
  {
    Appender app(d);
    app.append(StoredEvent{s, 7, 2.0, "phase", "{}"});
  }
  set_session_state(d, s, SessionState::interrupted, "2026-12-17T08:14:00Z");
  EXPECT_EQ(append_finished_session_event(d, s, 1.5, "marker", R"({"text":"a"})"), 8);
  EXPECT_EQ(append_finished_session_event(d, s, 30.0, "marker", R"({"text":"b"})"), 9);
  EXPECT_EQ(last_committed_seq(d, s), 9);
  EXPECT_FALSE(append_finished_session_event(d, s + 1, 1.0, "marker", "{}"));
  const std::vector<StoredEvent> events = read_events(d, s, 7, 10);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].payload_json, R"({"text":"a"})");
  EXPECT_EQ(events[1].t_s, 30.0);
}

// The newest live snapshot of each output, read alone.
TEST(SessionStore, TheLatestSnapshotOfAnOutputIsItsHighestSeq) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto s = create_session(d, a_session());
  EXPECT_FALSE(read_latest_snapshot(d, s, ModelOutput::vo2));
  Appender app(d);
  app.append(StoredSnapshot{s, 1, 5.0, ModelOutput::vo2, "{\"n\":1}"});
  app.append(StoredSnapshot{s, 2, 5.0, ModelOutput::vco2, "{\"n\":2}"});
  app.append(StoredSnapshot{s, 3, 10.0, ModelOutput::vo2, "{\"n\":3}"});
  EXPECT_EQ(read_latest_snapshot(d, s, ModelOutput::vo2)->seq, 3);
  EXPECT_EQ(read_latest_snapshot(d, s, ModelOutput::vco2)->json, "{\"n\":2}");
  EXPECT_FALSE(read_latest_snapshot(d, s + 1, ModelOutput::vo2));
}

// The identification grid, stored once per session at its end, read back whole.
TEST(SessionStore, TheGridIsStoredOnceAndReadBack) {
  TempDir dir;
  Database d = Database::open(dir / "s.db");
  const auto s = create_session(d, a_session());
  EXPECT_FALSE(read_grid(d, s));
  Appender app(d);
  const StoredGrid g{s, 3, "t,phase,vo2_ml_min\n1,0,300\n2,0,301.5\n"};
  app.append(g);
  EXPECT_EQ(read_grid(d, s), g);
  EXPECT_EQ(last_committed_seq(d, s), 3);
  EXPECT_THROW(app.append(StoredGrid{s, 4, "t\n"}), DbError);  // one per session
}

}  // namespace
}  // namespace physiod::db
