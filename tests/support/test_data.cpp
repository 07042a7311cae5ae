// The tests' reference data (see test_data.h).
#include "tests/support/test_data.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace physiod::test {

std::filesystem::path test_data_path(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(PHYSIOD_TEST_DATA_DIR) / relative;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    throw std::runtime_error("missing test data file " + p.string() + " (tests/data/ is part of the repository)");
  return p;
}

std::string read_test_data(const std::string& relative) {
  const std::filesystem::path p = test_data_path(relative);
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in && !in.eof()) throw std::runtime_error("cannot read test data file " + p.string());
  return s.str();
}

}  // namespace physiod::test
