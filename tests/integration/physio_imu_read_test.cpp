// The real physio binary: `physio imu-read --simulate` (the ICM-20948 device model on the
// simulated bus, in real time, read by the real driver) gives 50 imu lines and a summary
// whose readings are physical truths of the simulated motion: |accel| = standard gravity
// 9.80665 m/s^2 within 0.2 (a slow rotation adds only ~mm/s^2 of centripetal
// acceleration), |mag| = the 50 uT field within 2, |gyro| = the 0.5 rad/s rotation, the
// rate near the chip's 1125/11 = 102.27 Hz (loose: the machine is busy); a missing bus
// (exit 1, one stderr line naming it) and bad usage (exit 2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/process.h"

namespace physiod::test {
namespace {

using nlohmann::json;

double norm(const json& v) {
  const double x = v.at(0), y = v.at(1), z = v.at(2);
  return std::sqrt(x * x + y * y + z * z);
}

int count_lines(const std::string& s) {
  int n = 0;
  for (const char c : s) n += c == '\n';
  return n;
}

TEST(PhysioImuRead, SimulatedDeviceGivesPhysicalReadings) {
  const RunResult r = run({PHYSIO_BIN, "imu-read", "--simulate", "--count", "50", "--rate", "100"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::vector<json> imu;
  json summary;
  while (std::getline(lines, line)) {
    const json j = json::parse(line);
    if (j.at("class") == "imu") {
      imu.push_back(j);
    } else {
      ASSERT_EQ(j.at("class"), "summary") << line;
      summary = j;
    }
  }
  ASSERT_EQ(imu.size(), 50u);
  ASSERT_FALSE(summary.is_null());
  double worst_g = 0, worst_field = 0, worst_rate = 0;
  for (const json& j : imu) {
    worst_g = std::max(worst_g, std::abs(norm(j.at("accel_mps2")) - 9.80665));
    worst_field = std::max(worst_field, std::abs(norm(j.at("mag_uT")) - 50.0));
    worst_rate = std::max(worst_rate, std::abs(norm(j.at("gyro_rps")) - 0.5));
    EXPECT_GT(j.at("temp_c").get<double>(), 20.0);
    EXPECT_LT(j.at("temp_c").get<double>(), 30.0);
  }
  EXPECT_LT(worst_g, 0.2);
  EXPECT_LT(worst_field, 2.0);
  EXPECT_LT(worst_rate, 0.01);
  for (std::size_t i = 1; i < imu.size(); ++i)
    EXPECT_GT(imu[i].at("t_s").get<double>(), imu[i - 1].at("t_s").get<double>());
  EXPECT_EQ(summary.at("samples"), 50);
  const double rate = summary.at("rate_hz");
  EXPECT_GT(rate, 0.6 * 102.27);  // a busy machine may make the reader skip samples
  EXPECT_LT(rate, 1.2 * 102.27);
  EXPECT_EQ(summary.at("errors"), 0);
  EXPECT_EQ(summary.at("source"), "simulated");
  EXPECT_NE(r.err.find("simulated"), std::string::npos) << r.err;  // it says it is a simulation
  std::printf("[ measured ] imu-read --simulate: 50 samples, |a|-g worst %.4f m/s^2, |B|-50 worst %.3f uT, "
              "rate %.3f Hz, drops %d\n",
              worst_g, worst_field, rate, summary.at("drops").get<int>());
}

TEST(PhysioImuRead, MissingBusIsOneLineAndExit1) {
  const RunResult r = run({PHYSIO_BIN, "imu-read", "--bus", "/dev/i2c-77", "--count", "1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("/dev/i2c-77"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(PhysioImuRead, BadUsageIsExit2) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--address", "0x42"}, {"--address", "banana"}, {"--rate", "5000"}, {"--count", "0"},
           {"--drdy", "gpiochip0"}, {"--bogus"}, {"--bus"}}) {
    std::vector<std::string> argv = {PHYSIO_BIN, "imu-read"};
    argv.insert(argv.end(), args.begin(), args.end());
    const RunResult r = run(argv);
    EXPECT_EQ(r.exit_code, 2) << args[0];
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
  }
}

}  // namespace
}  // namespace physiod::test
