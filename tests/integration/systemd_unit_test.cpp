// The systemd unit (systemd/physiod.service) as systemd itself judges it, offline:
// `systemd-analyze security` rates its sandbox (exposure 0.0 = fully locked, 10.0 = none;
// the goal is <= 2.0, the unit before the hardening was 7.7), and `systemd-analyze verify`
// finds no error in it (with ExecStart= pointed at the binary just built, since nothing
// is installed in /usr/bin here). It also checks the directives the gateway depends on:
// devices by class (not PrivateDevices=, which hides /dev/i2c-*), no capabilities, only
// the state folder writable.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <string>

#include "tests/support/process.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

const std::string kUnit = std::string(PHYSIOD_SOURCE_DIR) + "/systemd/physiod.service";

TEST(SystemdUnit, ExposureIsAtMostTwo) {
  const RunResult r = run({"/usr/bin/env", "systemd-analyze", "security", "--offline=yes", kUnit});
  ASSERT_EQ(r.exit_code, 0) << "systemd-analyze (package systemd) must run: " << r.err;
  std::smatch m;
  const std::string all = r.out + r.err;
  ASSERT_TRUE(std::regex_search(all, m, std::regex(R"(Overall exposure level for physiod\.service: ([0-9.]+))")))
      << all;
  const double exposure = std::stod(m[1]);
  std::printf("systemd-analyze security --offline=yes: exposure %.1f\n", exposure);
  EXPECT_LE(exposure, 2.0) << all;
}

TEST(SystemdUnit, VerifiesCleanAndOpensOnlyWhatPhysiodNeeds) {
  std::ifstream in(kUnit);
  const std::string unit((std::istreambuf_iterator<char>(in)), {});
  ASSERT_FALSE(unit.empty()) << kUnit;
  for (const char* line : {"DevicePolicy=closed\n", "DeviceAllow=char-i2c rw\n", "DeviceAllow=char-gpiochip rw\n",
                           "DeviceAllow=char-ttyUSB rw\n", "DeviceAllow=char-ttyACM rw\n", "CapabilityBoundingSet=\n",
                           "SystemCallFilter=@system-service\n", "ProtectProc=invisible\n", "RestrictNamespaces=yes\n",
                           "UMask=0077\n", "ReadWritePaths=/var/lib/physiod\n", "After=network.target modprobe@i2c_dev.service physiod.socket\n"})
    EXPECT_NE(unit.find(line), std::string::npos) << "missing " << line;
  EXPECT_EQ(unit.find("\nPrivateDevices="), std::string::npos) << "PrivateDevices= hides the I2C bus";

  TempDir dir;
  const std::string built = std::regex_replace(unit, std::regex("/usr/bin/physiod"), PHYSIOD_BIN);
  write_file(dir / "physiod.service", built);
  const RunResult v = run({"/usr/bin/env", "systemd-analyze", "verify", (dir / "physiod.service").string()});
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(v.out + v.err, "") << "systemd-analyze verify complains";
}

}  // namespace
}  // namespace physiod::test
