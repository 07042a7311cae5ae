// SQL on a daemon's database file from outside, for integration tests: each call opens a
// connection of its own (read-only for queries, with a busy timeout so that a running
// daemon's writer does not make it fail), runs one statement and closes it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace physiod::test {

// Runs one SQL statement read-write; true when it succeeded.
bool execute(const std::filesystem::path& db, const std::string& sql);

// Every row of one query, each as text columns ("" for NULL); empty when it failed.
std::vector<std::vector<std::string>> query_rows(const std::filesystem::path& db, const std::string& sql);

// The first row of one query (empty when there is none or it failed).
std::vector<std::string> query(const std::filesystem::path& db, const std::string& sql);

// How many rows of session `session` with a sequence number up to `h` a physiod database
// holds, over every table that numbers its rows (breaths, events, raw IMU chunks, model
// snapshots, models); -1 when a query failed.
long long session_rows_up_to(const std::filesystem::path& db, long long session, long long h);

}  // namespace physiod::test
