// The real physio binary: `physio phase` on the x-io foot-IMU level-walking recordings
// (/work/shared/data/xio-level-walk, level walking only: strides found, none ascent or
// descent, the spread of dz printed), on a simulated stair session written as t,ax,...
// in g and deg/s (seed 7), and every bad input (exit code and one line on stderr).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "model/phase/ankle_simulator.h"
#include "tests/support/process.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_data.h"

namespace physiod::test {
namespace {

using nlohmann::json;

std::string data_file(const std::string& name) {
  return test_data_path("xio-level-walk/" + name).string();
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

void expect_level_walk(const std::string& name, int min_strides) {
  const RunResult r = run({PHYSIO_BIN, "phase", "--csv", data_file(name)});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  const json j = json::parse(r.out);
  const auto& strides = j.at("strides");
  int level = 0;
  double lo = 1e9, hi = -1e9, sum = 0.0, sum2 = 0.0;
  for (const auto& s : strides) {
    const double dz = s.at("dz_m").get<double>();
    lo = std::min(lo, dz), hi = std::max(hi, dz), sum += dz, sum2 += dz * dz;
    EXPECT_EQ(s.at("class"), "level") << name << " stride at " << s.at("start") << " s, dz " << dz << " m";
    level += s.at("class") == "level";
    EXPECT_LT(s.at("start").get<double>(), s.at("end").get<double>());
  }
  const double n = static_cast<double>(strides.size());
  const double mean = sum / n, sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
  std::printf("[ measured ] %s: %zu strides (%d level), dz min %.3f max %.3f mean %.3f sd %.3f m\n", name.c_str(),
              strides.size(), level, lo, hi, mean, sd);
  EXPECT_GE(static_cast<int>(strides.size()), min_strides);
  for (const auto& p : j.at("phases")) {
    EXPECT_NE(p.at("phase"), "ascending");
    EXPECT_NE(p.at("phase"), "descending");
  }
  std::printf("[ measured ] %s", r.err.c_str());
  // The mount and the leg's rotation axis found (issue 16): a foot, the axis across the
  // foot (perpendicular to up); the summary line says so.
  EXPECT_EQ(j.at("mount").at("found"), "foot") << name;
  EXPECT_EQ(j.at("mount").at("given"), "auto") << name;
  EXPECT_TRUE(j.at("axis").at("found").get<bool>()) << name;
  EXPECT_NEAR(j.at("axis").at("axis_up_deg").get<double>(), 90.0, 5.0) << name;
  EXPECT_NE(r.err.find("mount foot (found), main rotation axis"), std::string::npos) << r.err;
  // A mount given is checked against the data, not believed blindly.
  const RunResult shank = run({PHYSIO_BIN, "phase", "--csv", data_file(name), "--mount", "shank"});
  ASSERT_EQ(shank.exit_code, 0) << shank.err;
  EXPECT_EQ(lines(shank.err), 1) << shank.err;
  EXPECT_NE(shank.err.find("mount shank (given; the data look like a foot)"), std::string::npos) << shank.err;
}

TEST(PhysioPhase, XioShortWalkIsLevel) { expect_level_walk("short_walk.csv", 12); }
TEST(PhysioPhase, XioLongWalkIsLevel) { expect_level_walk("long_walk.csv", 30); }

TEST(PhysioPhase, SimulatedStairsInGAndDpsToAFile) {
  // Seed 7: 2 flights of 5 strides up and down, written as t,ax..gz in g and deg/s.
  phase::AnkleSimulatorOptions o;
  o.seed = 7;
  const phase::SimulatedSession sim = phase::simulate_ankle_session(phase::stair_session_script(2, 5), o);
  ASSERT_TRUE(sim.ok) << sim.message;
  TempDir dir;
  const std::string csv = (dir.path() / "stairs.csv").string(), out = (dir.path() / "phase.json").string();
  {
    std::ofstream f(csv);
    f << "t,ax,ay,az,gx,gy,gz\n";
    f.precision(10);
    const double g = 9.80665, deg = 180.0 / std::numbers::pi;
    for (const auto& s : sim.samples)
      f << s.t_s << ',' << s.accel_mps2.x() / g << ',' << s.accel_mps2.y() / g << ',' << s.accel_mps2.z() / g << ','
        << s.gyro_rads.x() * deg << ',' << s.gyro_rads.y() * deg << ',' << s.gyro_rads.z() * deg << '\n';
  }
  const RunResult r = run({PHYSIO_BIN, "phase", "--csv", csv, "--units", "g,dps", "--rate", "200", "--json", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  std::ifstream f(out);
  const json j = json::parse(f);
  int ascent = 0, descent = 0;
  for (const auto& s : j.at("strides")) ascent += s.at("class") == "ascent", descent += s.at("class") == "descent";
  int true_ascent = 0, true_descent = 0;
  for (const auto& s : sim.strides)
    true_ascent += s.stride_class == phase::StrideClass::ascent, true_descent += s.stride_class == phase::StrideClass::descent;
  std::printf("[ measured ] simulated stairs via the CLI: %zu strides (%d ascent, %d descent; true %zu, %d, %d)\n",
              j.at("strides").size(), ascent, descent, sim.strides.size(), true_ascent, true_descent);
  EXPECT_EQ(j.at("strides").size(), sim.strides.size());
  EXPECT_EQ(ascent, true_ascent);
  EXPECT_EQ(descent, true_descent);
  bool saw_up = false, saw_down = false;
  for (const auto& p : j.at("phases")) saw_up |= p.at("phase") == "ascending", saw_down |= p.at("phase") == "descending";
  EXPECT_TRUE(saw_up && saw_down);

  // The same file with SI units claimed: accelerations 9.8 times too small, no stance passes.
  const RunResult si = run({PHYSIO_BIN, "phase", "--csv", csv});
  EXPECT_EQ(si.exit_code, 0) << si.err;
  EXPECT_EQ(json::parse(si.out).at("strides").size(), 0u);
}

struct BadCase {
  const char* what;
  std::string text;
  const char* needle;
};

TEST(PhysioPhase, BadInputIsOneLineAndExit1) {
  std::string ok_rows;
  for (int i = 0; i < 400; ++i) ok_rows += std::to_string(i * 0.005) + ",0,0,9.8,0,0,0\n";
  const std::vector<BadCase> cases = {
      {"missing column", "t,ax,ay,az,gx,gy\n0,0,0,9.8,0,0\n", "no column 'gz'"},
      {"non-numeric", "t,ax,ay,az,gx,gy,gz\n0,0,0,9.8,0,0,0\n0.005,0,x,9.8,0,0,0\n", "line 3"},
      {"time backwards", "t,ax,ay,az,gx,gy,gz\n" + ok_rows + "1.0,0,0,9.8,0,0,0\n", "backwards"},
      {"too few samples", "t,ax,ay,az,gx,gy,gz\n0,0,0,9.8,0,0,0\n0.005,0,0,9.8,0,0,0\n", "too few samples"},
      {"empty cell", "t,ax,ay,az,gx,gy,gz\n" + ok_rows + "2.5,0,,9.8,0,0,0\n", "empty cells"},
      {"empty file", "", "physio phase"},
      {"below 40 Hz", [] {
         std::string t = "t,ax,ay,az,gx,gy,gz\n";
         for (int i = 0; i < 60; ++i) t += std::to_string(i * 0.05) + ",0,0,9.8,0,0,0\n";
         return t;
       }(), "at least 40 Hz"},
  };
  TempDir dir;
  for (const BadCase& c : cases) {
    const std::string path = (dir.path() / "bad.csv").string();
    std::ofstream(path) << c.text;
    const RunResult r = run({PHYSIO_BIN, "phase", "--csv", path});
    EXPECT_EQ(r.exit_code, 1) << c.what << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << c.what << ": " << r.err;
    EXPECT_TRUE(r.err.starts_with("physio phase: ")) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.what << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.what;
  }
  const RunResult missing = run({PHYSIO_BIN, "phase", "--csv", (dir.path() / "nope.csv").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(lines(missing.err), 1) << missing.err;
}

TEST(PhysioPhase, BadUsageIsExit2) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"phase"}, {"phase", "--csv"}, {"phase", "--csv", "x.csv", "--units", "furlongs"},
        {"phase", "--csv", "x.csv", "--rate", "0"}, {"phase", "--csv", "x.csv", "--bogus", "1"},
        {"phase", "--csv", "x.csv", "--columns", "a,b,c"}, {"phase", "stray"},
        {"phase", "--csv", "x.csv", "--mount", "knee"}}) {
    std::vector<std::string> argv{PHYSIO_BIN};
    argv.insert(argv.end(), args.begin(), args.end());
    const RunResult r = run(argv);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_TRUE(r.err.starts_with("physio phase: ")) << r.err;
  }
}

TEST(PhysioPhase, ColumnsOptionRenames) {
  // The x-io short walk with its columns named by --columns: the same strides as the mapping.
  const std::string f = data_file("short_walk.csv");
  const RunResult mapped = run({PHYSIO_BIN, "phase", "--csv", f});
  const RunResult named = run({PHYSIO_BIN, "phase", "--csv", f, "--units", "g,dps", "--columns",
                               "Time (s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g),"
                               "Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s)"});
  ASSERT_EQ(mapped.exit_code, 0) << mapped.err;
  ASSERT_EQ(named.exit_code, 0) << named.err;
  EXPECT_EQ(json::parse(mapped.out), json::parse(named.out));
}

}  // namespace
}  // namespace physiod::test
