// The real physio binary: `physio calibrate` on simulated 12-pose data written by this
// test (its own simulation, independent of model/calibration/pose_simulator): pose means
// and a continuous tumble at 50 Hz, the accelerometer alone and the magnetometer with it,
// the reference stated or from WMM2025; the JSON applied to the raw data and compared
// with the truth; and every bad input (exit code and one line on stderr).
//
// Frames: level frame east-north-up; gravity reads +g up; the field is F (0, cos I, -sin I)
// there. A pose is the rotation R (level <- sensor): the sensor sees a = R^T (0, 0, g) and
// m = R^T F (0, cos I, -sin I). Raw = D v + b (+ noise), so the ideal calibration is
// G = D^-1, o = -D^-1 b.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/process.h"
#include "tests/support/rng.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

using nlohmann::json;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.80665;
constexpr double kFieldUt = 50.0;
constexpr double kInclinationDeg = 60.0;

struct Truth {
  Matrix3d da, dm;  // raw = D v + b
  Vector3d ba, bm;
};

// Accelerometer 4 % scale errors, 2 % misalignment, 0.04 g offsets (in m/s^2 raw); the
// magnetometer with soft iron (scales 0.92-1.07, off-diagonals up to 0.06) and hard iron
// of 20-35 uT.
Truth documented_truth() {
  Truth t;
  t.da << 1.04, 0.02, -0.01, 0.02, 0.97, 0.015, -0.01, 0.015, 1.03;
  t.ba << 0.39, -0.29, 0.2;
  t.dm << 1.07, 0.06, -0.03, 0.06, 0.92, 0.04, -0.03, 0.04, 1.01;
  t.bm << 25.0, -35.0, 20.0;
  return t;
}

Vector3d field_level() {
  const double i = kInclinationDeg * kPi / 180.0;
  return kFieldUt * Vector3d(0.0, std::cos(i), -std::sin(i));
}

// The pose whose up direction in the sensor frame is u, turned by heading h about the vertical.
Matrix3d pose(const Vector3d& u_sensor, double heading_rad) {
  const Vector3d up = u_sensor.normalized();
  const Vector3d helper = std::abs(up.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d r1 = (helper - helper.dot(up) * up).normalized();
  const Vector3d r2 = up.cross(r1);
  Matrix3d r0;
  r0.row(0) = r1.transpose();
  r0.row(1) = r2.transpose();
  r0.row(2) = up.transpose();
  return Eigen::AngleAxisd(heading_rad, Vector3d::UnitZ()).toRotationMatrix() * r0;
}

std::vector<Matrix3d> icosahedron_poses() {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vector3d> ups;
  for (const double a : {-1.0, 1.0})
    for (const double b : {-phi, phi}) {
      ups.emplace_back(0.0, a, b);
      ups.emplace_back(a, b, 0.0);
      ups.emplace_back(b, 0.0, a);
    }
  std::vector<Matrix3d> poses;
  for (std::size_t k = 0; k < ups.size(); ++k) poses.push_back(pose(ups[k], (37.0 * static_cast<double>(k)) * kPi / 180.0));
  return poses;
}

struct Sample {
  Vector3d accel, mag, gyro;
};

Sample observe(const Matrix3d& r, const Truth& t, double noise, Rng& rng) {
  const Vector3d a = r.transpose() * Vector3d(0, 0, kG), m = r.transpose() * field_level();
  Sample s;
  s.accel = t.da * a + t.ba;
  s.mag = t.dm * m + t.bm;
  for (int k = 0; k < 3; ++k) {
    s.accel(k) += noise * kG * rng.normal();
    s.mag(k) += noise * kFieldUt * rng.normal();
  }
  s.gyro.setZero();
  return s;
}

std::string csv_of(const std::vector<std::pair<double, Sample>>& rows, bool gyro) {
  std::ostringstream s;
  s.precision(10);
  s << "t,ax,ay,az,mx,my,mz" << (gyro ? ",gx,gy,gz" : "") << '\n';
  for (const auto& [t, v] : rows) {
    s << t << ',' << v.accel(0) << ',' << v.accel(1) << ',' << v.accel(2) << ',' << v.mag(0) << ',' << v.mag(1) << ','
      << v.mag(2);
    if (gyro) s << ',' << v.gyro(0) << ',' << v.gyro(1) << ',' << v.gyro(2);
    s << '\n';
  }
  return s.str();
}

// Twelve pose means at 0.3 % noise (seed 501).
std::string pose_csv() {
  Rng rng(501);
  const Truth t = documented_truth();
  std::vector<std::pair<double, Sample>> rows;
  const auto poses = icosahedron_poses();
  for (std::size_t k = 0; k < poses.size(); ++k) rows.emplace_back(static_cast<double>(k), observe(poses[k], t, 0.003, rng));
  return csv_of(rows, false);
}

// A continuous tumble at 50 Hz: 4 s still in each pose, 2 s slerp between poses, gyro from
// the rotation between samples, 0.2 % noise (seed 502). Other holds and rates on request.
std::string tumble_csv(double kHold = 4.0, double kRate = 50.0) {
  Rng rng(502);
  const Truth t = documented_truth();
  const auto poses = icosahedron_poses();
  constexpr double kMove = 2.0;
  std::vector<std::pair<double, Sample>> rows;
  double time = 0.0;
  Eigen::Quaterniond previous(poses[0]);
  auto emit = [&](const Eigen::Quaterniond& q) {
    Sample s = observe(q.toRotationMatrix(), t, 0.002, rng);
    const Eigen::AngleAxisd step(previous.conjugate() * q);  // body-frame increment
    s.gyro = step.axis() * step.angle() * kRate;
    rows.emplace_back(time, s);
    previous = q;
    time += 1.0 / kRate;
  };
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Quaterniond q(poses[k]);
    for (int i = 0; i < static_cast<int>(kHold * kRate); ++i) emit(q);
    if (k + 1 < poses.size()) {
      const Eigen::Quaterniond next(poses[k + 1]);
      for (int i = 1; i <= static_cast<int>(kMove * kRate); ++i) emit(q.slerp(i / (kMove * kRate), next));
    }
  }
  return csv_of(rows, true);
}

Matrix3d matrix_of(const json& g) {
  Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = g.at(i).at(j).get<double>();
  return m;
}
Vector3d vector_of(const json& o) { return {o.at(0).get<double>(), o.at(1).get<double>(), o.at(2).get<double>()}; }

// The calibration applied to noise-free raw data of 200 random orientations (seed 503):
// worst relative error of the calibrated vector against the truth.
double worst_error(const json& cal, bool mag) {
  const Matrix3d g = matrix_of(cal.at("G"));
  const Vector3d o = vector_of(cal.at("o"));
  const Truth t = documented_truth();
  Rng rng(503);
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalized();
    const Matrix3d r = q.toRotationMatrix();
    const Vector3d truth = mag ? Vector3d(r.transpose() * field_level()) : Vector3d(r.transpose() * Vector3d(0, 0, kG));
    const Vector3d raw = mag ? Vector3d(t.dm * truth + t.bm) : Vector3d(t.da * truth + t.ba);
    worst = std::max(worst, (g * raw + o - truth).norm() / truth.norm());
  }
  return worst;
}

class PhysioCalibrate : public ::testing::Test {
 protected:
  TempDir dir;
};

TEST_F(PhysioCalibrate, AccelerometerFromPoseMeans) {
  write_file(dir / "poses.csv", pose_csv());
  const RunResult r = run({PHYSIO_BIN, "calibrate", "--csv", (dir / "poses.csv").string(), "--sensor", "accel",
                           "--raw-units", "m/s^2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("sensor"), "accel");
  EXPECT_EQ(j.at("method"), "accel9");
  EXPECT_EQ(j.at("convention"), "v_cal = G*v_raw + o");
  EXPECT_EQ(j.at("units").at("raw"), "m/s^2");
  EXPECT_NEAR(j.at("reference").at("g_mps2").get<double>(), kG, 1e-12);
  EXPECT_EQ(j.at("quality").at("observations"), 12);
  EXPECT_LT(j.at("quality").at("after").at("sd").get<double>(), 0.005);
  const double worst = worst_error(j, false);
  std::printf("[ measured ] accel9 from 12 pose means at 0.3 %% noise: SD %.4f, worst error over 200 orientations %.4f\n",
              j.at("quality").at("after").at("sd").get<double>(), worst);
  EXPECT_LT(worst, 0.01);
}

TEST_F(PhysioCalibrate, MagnetometerWithItsAccelerometerAndAStatedField) {
  write_file(dir / "poses.csv", pose_csv());
  const RunResult accel = run({PHYSIO_BIN, "calibrate", "--csv", (dir / "poses.csv").string(), "--sensor", "accel",
                               "--json", (dir / "accel.json").string()});
  ASSERT_EQ(accel.exit_code, 0) << accel.err;
  // (ical12 is exactly determined on 12 poses and needs headings chosen for it: the guided
  // design of pose_set.h; tests/model/calibration_test.cpp checks it there.)
  for (const std::string method : {"combined", "ical9", "ellipsoid9"}) {
    const RunResult r = run({PHYSIO_BIN, "calibrate", "--csv", (dir / "poses.csv").string(), "--sensor", "mag",
                             "--method", method, "--accel-cal", (dir / "accel.json").string(), "--field-uT", "50",
                             "--inclination-deg", "60", "--raw-units", "uT"});
    ASSERT_EQ(r.exit_code, 0) << method << ": " << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j.at("method"), method);
    EXPECT_FALSE(j.contains("accel_calibration"));
    const double sd = j.at("quality").at("after").at("sd").get<double>();
    const double worst = worst_error(j, true);
    std::printf("[ measured ] %s: SD %.4f (before %.4f), inclination error rms %.3f deg, worst vector error %.4f\n",
                method.c_str(), sd, j.at("quality").at("before").at("sd").get<double>(),
                j.at("quality").at("inclination_error_rms_deg").get<double>(), worst);
    EXPECT_LT(sd, 0.01) << method;
    // combined (full G) recovers the field vector itself; the symmetric ones too here,
    // since the truth's soft iron is symmetric and the frames agree.
    EXPECT_LT(worst, 0.03) << method;
  }
}

TEST_F(PhysioCalibrate, MagnetometerFromATumbleWithWmmReference) {
  write_file(dir / "tumble.csv", tumble_csv());
  // The WMM2025 field at 80 N 0 E on 2025-01-01 (the first official test point):
  // F = 55179.6 nT, I = 83.21 deg. The data were simulated with F = 50 uT and I = 60 deg,
  // so the calibration is scaled to the WMM field and the inclination check fails.
  const RunResult wrong = run({PHYSIO_BIN, "calibrate", "--csv", (dir / "tumble.csv").string(), "--sensor", "mag",
                               "--lat", "80", "--lon", "0", "--date", "2025-01-01"});
  ASSERT_EQ(wrong.exit_code, 1) << wrong.err;
  EXPECT_NE(wrong.err.find("not accepted"), std::string::npos) << wrong.err;
  const json w = json::parse(wrong.out);
  EXPECT_NEAR(w.at("reference").at("field_uT").get<double>(), 55.18, 0.01);
  EXPECT_NEAR(w.at("reference").at("inclination_deg").get<double>(), 83.21, 0.01);

  const RunResult r = run({PHYSIO_BIN, "calibrate", "--csv", (dir / "tumble.csv").string(), "--sensor", "mag",
                           "--field-uT", "50", "--inclination-deg", "60"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("quality").at("observations"), 12) << r.err;
  ASSERT_TRUE(j.contains("accel_calibration"));
  EXPECT_EQ(j.at("accel_calibration").at("method"), "accel9");
  const double worst = worst_error(j, true);
  std::printf("[ measured ] tumble, auto -> %s: SD %.4f, worst vector error %.4f; %s", j.at("method").get<std::string>().c_str(),
              j.at("quality").at("after").at("sd").get<double>(), worst, r.err.c_str());
  EXPECT_LT(j.at("quality").at("after").at("sd").get<double>(), 0.01);
  EXPECT_LT(worst, 0.03);
}

// Twelve poses held 0.5 s each at 100 Hz: too short to count as poses, and the message says
// what was found, how long a hold must be, and that --input poses takes every row.
TEST_F(PhysioCalibrate, HoldsTooShortAreSaidSo) {
  write_file(dir / "short.csv", tumble_csv(0.5, 100.0));
  const RunResult r = run({PHYSIO_BIN, "calibrate", "--csv", (dir / "short.csv").string(), "--sensor", "accel",
                           "--field-uT", "50", "--inclination-deg", "60"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("0 poses given, accel9 needs at least 10; the recording has 12 still stretches of 0.2 s or more, "
                       "the longest 0.5 s, but a pose counts only when held still for 2.0 s"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("--input poses"), std::string::npos) << r.err;
}

TEST_F(PhysioCalibrate, BadInputIsOneLineAndTheRightExitCode) {
  write_file(dir / "poses.csv", pose_csv());
  const std::string poses = (dir / "poses.csv").string();
  struct Case {
    std::vector<std::string> args;
    int exit_code;
    std::string needle;
  };
  std::string alike = "t,ax,ay,az,mx,my,mz\n";
  for (int k = 0; k < 12; ++k) alike += std::to_string(k) + ",0.01,0.02,9.81,20,1,-40\n";
  write_file(dir / "alike.csv", alike);
  write_file(dir / "nomag.csv", "t,ax,ay,az\n0,0,0,9.8\n");
  write_file(dir / "bad.json", "{\"sensor\":\"accel\"}");
  const std::vector<Case> cases = {
      {{"--csv", poses}, 2, "--sensor"},
      {{"--csv", poses, "--sensor", "mag"}, 2, "local field"},
      {{"--csv", poses, "--sensor", "mag", "--field-uT", "50"}, 2, "go together"},
      {{"--csv", poses, "--sensor", "mag", "--method", "bogus", "--field-uT", "50", "--inclination-deg", "60"}, 2, "--method"},
      {{"--csv", poses, "--sensor", "accel", "--method", "ical9"}, 2, "--method"},
      {{"--csv", poses, "--sensor", "gyro"}, 2, "--sensor"},
      {{"--csv", poses, "--sensor", "mag", "--lat", "10", "--lon", "0", "--field-uT", "50", "--inclination-deg", "60"}, 2, "not both"},
      {{"--csv", poses, "--sensor", "mag", "--lat", "10", "--lon", "0", "--date", "2031-01-01"}, 1, "2030"},
      {{"--csv", poses, "--sensor", "mag", "--lat", "10", "--lon", "0", "--date", "2025-02-30"}, 1, "bad date"},
      {{"--csv", (dir / "missing.csv").string(), "--sensor", "accel"}, 1, "missing.csv"},
      {{"--csv", (dir / "nomag.csv").string(), "--sensor", "accel"}, 1, "no column 'mx'"},
      {{"--csv", (dir / "alike.csv").string(), "--sensor", "accel"}, 1, "too alike"},
      {{"--csv", poses, "--sensor", "mag", "--accel-cal", (dir / "bad.json").string(), "--field-uT", "50",
        "--inclination-deg", "60"}, 1, "method"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv = {PHYSIO_BIN, "calibrate"};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const RunResult r = run(argv);
    std::string shown;
    for (const std::string& a : c.args) shown += a + " ";
    EXPECT_EQ(r.exit_code, c.exit_code) << shown << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << shown;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << shown << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << shown << "\n" << r.err;
  }
}

}  // namespace
}  // namespace physiod::test
