// The IMU inside the real physiod binary (daemon/imu_service.h), seen through
// GET /api/v1/health with the real `physio health` client:
//  - --simulate: the ICM-20948 device model, fed the simulated stair-session ankle, read
//    by the real driver through the virtual INT line: the device streams at the chip's
//    1125/11 = 102.27 Hz (the sample count over wall time, loose: the machine is busy),
//    with no transfer error, reset or FIFO overflow, and the phase detector on the live
//    samples reports the rest start of the cycle;
//  - hardware with no such bus: the device is "reconnecting" with the open error, and
//    the daemon serves on;
//  - a bad IMU configuration exits 2 naming the key, before anything is opened.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

using Clock = std::chrono::steady_clock;

// "...; 893 samples, ..." -> 893; -1 when absent.
long samples_in(const nlohmann::json& device) {
  if (!device.is_object()) return -1;
  const std::string detail = device["detail"];
  const std::size_t at = detail.find(" samples,");
  if (at == std::string::npos) return -1;
  const std::size_t from = detail.rfind(' ', at - 1);
  return std::stol(detail.substr(from + 1, at - from - 1));
}

bool streaming(const nlohmann::json& d) { return d.is_object() && d["state"] == "streaming" && samples_in(d) > 0; }

TEST(PhysiodImu, SimulatedIcm20948StreamsAtTheChipsRate) {
  TempDir dir;
  Process p({PHYSIOD_BIN, "--db", (dir / "s.db").string(), "--listen", "127.0.0.1:0", "--simulate"});
  const std::string url = daemon_url(p);
  ASSERT_FALSE(url.empty()) << p.output();
  nlohmann::json d = wait_for_device(url, "imu", std::chrono::seconds(20), streaming);
  ASSERT_TRUE(streaming(d)) << d.dump() << "\n" << p.output();
  EXPECT_EQ(d["source"], "simulated");
  const std::string detail = d["detail"];
  EXPECT_NE(detail.find("ICM-20948 at 102.3 Hz (direct)"), std::string::npos) << detail;
  const long n0 = samples_in(d);
  const auto t0 = Clock::now();
  usleep(2'000'000);
  d = device_health(url, "imu");
  const long n1 = samples_in(d);
  const double rate_hz = static_cast<double>(n1 - n0) / std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GT(rate_hz, 0.6 * 102.27) << d.dump();
  EXPECT_LT(rate_hz, 1.4 * 102.27) << d.dump();
  const std::string after = d["detail"];
  for (const char* zero : {" 0 transfer errors", " 0 resets", " 0 FIFO overflows"})
    EXPECT_NE(after.find(zero), std::string::npos) << after;
  // The simulated athlete stands for the first 2 minutes of the cycle, and the phase
  // detector running on the live samples says so.
  EXPECT_NE(after.find("; phase rest (confidence 1.00)"), std::string::npos) << after;
  std::printf("[ measured ] physiod --simulate IMU: %ld samples in the 2 s window, %.1f Hz by the wall clock\n",
              n1 - n0, rate_hz);
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(std::chrono::seconds(3)), 0);
  EXPECT_NE(p.output().find("<6>physiod: imu streaming: ICM-20948"), std::string::npos) << p.output();
}

TEST(PhysiodImu, AMissingBusIsReportedAndTheDaemonServesOn) {
  TempDir dir;
  const std::string bus = (dir / "i2c-9").string();
  write_file(dir / "physiod.json", nlohmann::json{{"imu", {{"i2c_bus", bus}}}, {"gas", {{"port", (dir / "tty").string()}}}}.dump());
  Process p({PHYSIOD_BIN, "--config", (dir / "physiod.json").string(), "--db", (dir / "s.db").string(), "--listen",
             "127.0.0.1:0"});
  const std::string url = daemon_url(p);
  ASSERT_FALSE(url.empty()) << p.output();
  const nlohmann::json d = wait_for_device(url, "imu", std::chrono::seconds(5),
                                           [](const nlohmann::json& x) { return x.is_object() && x["state"] == "reconnecting"; });
  EXPECT_EQ(d["state"], "reconnecting") << d.dump();
  EXPECT_EQ(d["source"], "hardware");
  const std::string detail = d["detail"];
  EXPECT_NE(detail.find("cannot open " + bus + ": No such file or directory"), std::string::npos) << detail;
  EXPECT_NE(detail.find("retrying in 5 s"), std::string::npos) << detail;
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(std::chrono::seconds(3)), 0);
  EXPECT_NE(p.output().find("<4>physiod: imu reconnecting: cannot open " + bus), std::string::npos) << p.output();
}

TEST(PhysiodImu, BadImuConfigurationExitsWithCode2AndNamesTheKey) {
  TempDir dir;
  const struct {
    nlohmann::json imu;
    std::string says;
  } cases[] = {
      {{{"rate_hz", 2000}}, "key 'imu.rate_hz': 2000 is out of range"},
      {{{"rate_hz", "fast"}}, "key 'imu.rate_hz': expected an integer"},
      {{{"drdy_chip", ""}, {"drdy_line", 17}}, "key 'imu.drdy_chip'"},
  };
  for (const auto& c : cases) {
    write_file(dir / "bad.json", nlohmann::json{{"imu", c.imu}}.dump());
    const RunResult r = run({PHYSIOD_BIN, "--config", (dir / "bad.json").string(), "--db", (dir / "x.db").string()});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace physiod::test
