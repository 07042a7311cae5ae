// The SQLite store: WAL, foreign keys, migrations, refusal of newer schemas, integrity.
#include "db/database.h"

#include <gtest/gtest.h>

#include "db/schema.h"
#include "tests/support/temp_dir.h"

namespace physiod::db {
namespace {

using physiod::test::TempDir;

TEST(Database, NewDatabaseIsMigratedToTheLatestSchemaInWalWithForeignKeys) {
  TempDir dir;
  const Database d = Database::open(dir / "a.db");
  EXPECT_EQ(d.report().found_schema_version, 0);
  EXPECT_EQ(d.report().schema_version, latest_schema_version());
  EXPECT_EQ(d.report().journal_mode, "wal");
  EXPECT_TRUE(d.report().foreign_keys);
  EXPECT_EQ(d.report().integrity, "ok");
  auto s = d.prepare("SELECT count(*) FROM sqlite_master WHERE type='table' AND name IN ('sessions','breaths','events')");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.column_int(0), 3);
}

TEST(Database, ReopeningKeepsDataAndDoesNotReapplyMigrations) {
  TempDir dir;
  {
    Database d = Database::open(dir / "a.db");
    d.exec("INSERT INTO sessions (started_utc) VALUES ('2026-12-13T10:00:00Z')");
  }
  const Database d = Database::open(dir / "a.db");
  EXPECT_EQ(d.report().found_schema_version, latest_schema_version());
  auto s = d.prepare("SELECT count(*) FROM sessions");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.column_int(0), 1);
  auto v = d.prepare("SELECT count(*) FROM schema_version");
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.column_int(0), static_cast<std::int64_t>(migrations().size()));
}

TEST(Database, ForeignKeysAreEnforced) {
  TempDir dir;
  Database d = Database::open(dir / "a.db");
  EXPECT_THROW(d.exec("INSERT INTO breaths (session_id, t_s) VALUES (42, 1.0)"), DbError);
}

TEST(Database, NewerSchemaIsRefusedAndTheFileIsLeftUntouched) {
  TempDir dir;
  const auto path = dir / "future.db";
  {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(raw,
                           "CREATE TABLE schema_version (version INTEGER PRIMARY KEY, description TEXT, applied_utc TEXT);"
                           "INSERT INTO schema_version VALUES (999, 'from the future', 'x');",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(raw);
  }
  const std::string before = physiod::test::read_file(path);
  try {
    Database::open(path);
    FAIL() << "a newer schema was accepted";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 999, newer than this physiod knows"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(physiod::test::read_file(path), before);
  EXPECT_FALSE(std::filesystem::exists(path.string() + "-wal"));
}

TEST(Database, NotADatabaseIsAClearError) {
  TempDir dir;
  physiod::test::write_file(dir / "junk.db", std::string(4096, 'x'));
  try {
    Database::open(dir / "junk.db");
    FAIL();
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("not a readable SQLite database"), std::string::npos) << e.what();
  }
}

TEST(Database, MissingFolderIsAClearError) {
  EXPECT_THROW(Database::open("/nonexistent-folder-physiod/a.db"), DbError);
}

TEST(Database, CorruptionIsReportedByTheIntegrityCheck) {
  TempDir dir;
  const auto path = dir / "c.db";
  {
    Database d = Database::open(path);
    d.exec("PRAGMA journal_mode = DELETE");
    d.exec("CREATE TABLE big (x TEXT)");
    d.exec("CREATE INDEX big_x ON big(x)");
    for (int i = 0; i < 200; ++i)
      d.exec("INSERT INTO big VALUES ('" + std::string(200, static_cast<char>('a' + i % 26)) + std::to_string(i) + "')");
  }
  // Overwrite the middle of the file (index pages), keeping the header and schema page.
  std::string bytes = physiod::test::read_file(path);
  ASSERT_GT(bytes.size(), 16384u);
  for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 3000; ++i) bytes[i] = static_cast<char>(i * 7);
  physiod::test::write_file(path, bytes);
  std::string integrity;
  try {
    integrity = Database::open(path).report().integrity;
  } catch (const DbError& e) {
    integrity = e.what();  // a corruption that breaks even the schema read is also an error
  }
  EXPECT_NE(integrity, "ok");
}

}  // namespace
}  // namespace physiod::db
