// The reference data the tests read, kept in tests/data/ (each folder's README names the
// source and the licence), so that a plain clone runs every test. A missing or unreadable
// file throws std::runtime_error naming it: GoogleTest reports that as the test's
// failure, instead of the test going on with empty data (and, once, a segfault).
#pragma once

#include <filesystem>
#include <string>

namespace physiod::test {

// tests/data/<relative>, checked to exist.
std::filesystem::path test_data_path(const std::string& relative);

// The bytes of tests/data/<relative>.
std::string read_test_data(const std::string& relative);

}  // namespace physiod::test
