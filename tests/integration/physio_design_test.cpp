// The real physio binary: `physio design` prints the design figures (icosahedron:
// D = G = 1.000 for accel9; 0.737 and 0.667 for accel6, the closed forms 0.16^(1/6) and
// 2/3; octahedron optimal for accel6), reads a pose file (the octahedron's 6 axes written
// as numbers with a header give the built-in set's figures), and refuses bad usage (exit 2)
// and a malformed or singular file (exit 1), each with one line on stderr.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/process.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

using nlohmann::json;

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

json design(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {PHYSIO_BIN, "design"};
  argv.insert(argv.end(), args.begin(), args.end());
  const RunResult r = run(argv);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  std::printf("[ measured ] physio design %s %s: %s", args[1].c_str(), args[3].c_str(), r.out.c_str());
  return json::parse(r.out);
}

TEST(PhysioDesign, IcosahedronAndOctahedronFigures) {
  json j = design({"--model", "accel9", "--poses", "icosahedron"});
  EXPECT_EQ(j.at("model"), "accel9");
  EXPECT_EQ(j.at("poses"), "icosahedron");
  EXPECT_EQ(j.at("n"), 12);
  EXPECT_EQ(j.at("p"), 9);
  EXPECT_NEAR(j.at("d_efficiency").get<double>(), 1.000, 5e-4);
  EXPECT_NEAR(j.at("g_efficiency").get<double>(), 1.000, 5e-4);
  EXPECT_NEAR(j.at("max_leverage").get<double>(), 9.0, 1e-6);

  j = design({"--model", "accel6", "--poses", "icosahedron"});
  EXPECT_EQ(j.at("p"), 6);
  EXPECT_NEAR(j.at("d_efficiency").get<double>(), 0.737, 5e-4);
  EXPECT_NEAR(j.at("d_efficiency").get<double>(), std::pow(0.16, 1.0 / 6.0), 1e-5);
  EXPECT_NEAR(j.at("g_efficiency").get<double>(), 0.667, 5e-4);
  EXPECT_NEAR(j.at("g_efficiency").get<double>(), 2.0 / 3.0, 1e-6);

  j = design({"--model", "accel6", "--poses", "octahedron"});
  EXPECT_EQ(j.at("n"), 6);
  EXPECT_NEAR(j.at("d_efficiency").get<double>(), 1.000, 5e-4);
  EXPECT_NEAR(j.at("g_efficiency").get<double>(), 1.000, 5e-4);

  // The I-Calibration with the stored headings, at a stated inclination.
  j = design({"--model", "ical9", "--poses", "icosahedron", "--inclination-deg", "60"});
  EXPECT_EQ(j.at("inclination_deg"), 60.0);
  EXPECT_GT(j.at("d_efficiency").get<double>(), 0.85);  // 0.904: headings chosen for ical12 too (pose_set.cpp)
  EXPECT_LE(j.at("d_efficiency").get<double>(), 1.0 + 1e-6);
}

TEST(PhysioDesign, PoseFile) {
  TempDir dir;
  const std::string file = (dir / "poses.csv").string();
  write_file(file, "ux,uy,uz,heading_deg\n# the 6 axes\n1,0,0,0\n-1,0,0,0\n0,2,0,0\n\n0,-1,0,0\n0,0,1,0\n0,0,-1,0\n");
  const json j = design({"--model", "mcal6", "--poses", file});
  EXPECT_EQ(j.at("n"), 6);
  EXPECT_EQ(j.at("poses"), file);
  EXPECT_NEAR(j.at("d_efficiency").get<double>(), 1.000, 5e-4);
  // From stdin, without headings.
  const RunResult r = run({PHYSIO_BIN, "design", "--model", "accel6", "--poses", "-"}, "1,0,0\n-1,0,0\n0,1,0\n0,-1,0\n0,0,1\n0,0,-1\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(json::parse(r.out).at("g_efficiency").get<double>(), 1.0, 5e-4);
}

void expect_failure(const std::vector<std::string>& args, int code, const std::string& needle,
                    const std::string& stdin_text = {}) {
  std::vector<std::string> argv = {PHYSIO_BIN, "design"};
  argv.insert(argv.end(), args.begin(), args.end());
  const RunResult r = run(argv, stdin_text);
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(PhysioDesign, BadUsageAndBadFiles) {
  expect_failure({"--model", "accel7", "--poses", "icosahedron"}, 2, "bad value 'accel7' for --model");
  expect_failure({"--poses", "icosahedron"}, 2, "--model is required");
  expect_failure({"--model", "accel6"}, 2, "--poses is required");
  expect_failure({"--model", "ical9", "--poses", "icosahedron", "--inclination-deg", "95"}, 2, "--inclination-deg");
  expect_failure({"--model", "accel6", "--poses", "icosahedron", "--frobnicate", "1"}, 2, "unknown option");

  TempDir dir;
  const std::string bad = (dir / "bad.csv").string();
  write_file(bad, "ux,uy,uz\n1,0,0\n0,1,zero\n");
  expect_failure({"--model", "accel6", "--poses", bad}, 1, "bad.csv:3: not a row of numbers");
  write_file(bad, "1,0,0\n0,1,0,30\n");
  expect_failure({"--model", "accel6", "--poses", bad}, 1, "bad.csv:2: 4 values where the first pose had 3");
  write_file(bad, "1,0\n");
  expect_failure({"--model", "accel6", "--poses", bad}, 1, "bad.csv:1: 2 values");
  write_file(bad, "0,0,0\n");
  expect_failure({"--model", "accel6", "--poses", bad}, 1, "the up vector is zero");
  expect_failure({"--model", "accel6", "--poses", (dir / "missing.csv").string()}, 1, "cannot read");
  // Singular: the octahedron cannot determine the 9-parameter model; no heading for ical.
  expect_failure({"--model", "accel9", "--poses", "octahedron"}, 1, "singular design");
  write_file(bad, "1,0,0\n0,1,0\n0,0,1\n-1,0,0\n0,-1,0\n0,0,-1\n");
  expect_failure({"--model", "ical6", "--poses", bad}, 1, "needs a heading for every pose");
}

}  // namespace
}  // namespace physiod::test
