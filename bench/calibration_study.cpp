// The seed's magnetometer-calibration simulation study (seed 3.3.2 and 3.4.1), repeated
// for every method of model/calibration: 2000 runs, 500 at each tolerance angle 0, 30, 60
// and 90 deg (the magnetometer's axes rotated by R_x(phi) R_y(phi) R_z(phi) relative to the
// accelerometer's, seed eq. 3.31 to 3.34), the 12-pose icosahedron design.
//
// Per run (model/calibration/pose_simulator.h):
//  - accelerometer: D = I + E, every entry of E (scale on the diagonal, misalignment off it)
//    from U(-10 %, 10 %), offsets from U(-0.1 g, 0.1 g) (seed 3.4.1);
//  - magnetometer: the same error model in field units (D = I + E, E from U(-10 %, 10 %),
//    offsets from U(-0.1 F, 0.1 F)): the seed derives the simulated field from the
//    distorted acceleration "according to the inclination", which gives it errors of the
//    same relative size; F = 50 uT, I = 60 deg;
//  - noise: the seed's "weights of noise level U(-10 %, 10 %)" is read as a run-to-run
//    variation of a nominal sensor noise: SD = 0.5 % of the magnitude per axis times
//    (1 + w), w from U(-10 %, 10 %). (Read literally as uniform noise of up to 10 % of the
//    magnitude on every component, no calibration could bring the magnitude SD below
//    ~6 %: the noise alone has that spread.)
//  - the 12 icosahedron up-directions at the headings of the guided design
//    (model/calibration/pose_set.h).
// Each magnetometer method runs with the accelerometer calibrated first (accel9), and the
// I-Calibrations also with the raw accelerometer (the seed's second study, Fig. 3.7).
// Reported per tolerance angle: the median and 90th percentile over the runs of the range
// and SD of the normalised magnitude |m_cal| / F (seed Fig. 3.5) and of the heading RMS
// error of a tilt-compensated compass (model/calibration/quality.h) in the calibrated
// accelerometer's frame (see in_accel_frame), plus the runs whose status was not ok. Random numbers: physiod::Rng (model/common/rng.h) seeded with 2019, the
// run's errors drawn in the order accelerometer, magnetometer, noise weight.
//
// Run: build/release/bench/physiod_calibration_study [runs_per_angle] > report.md
// The report of record is bench/reports/calibration_study.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "model/calibration/calibrate.h"
#include "model/calibration/pose_set.h"
#include "model/calibration/pose_simulator.h"
#include "model/calibration/quality.h"
#include "model/common/units.h"

namespace {

namespace cal = physiod::calibration;

constexpr std::uint32_t kSeed = 2019;

struct Series {
  std::vector<double> range, sd, heading;
  int failed = 0;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double h = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

struct Row {
  std::string name;
  std::optional<cal::Method> method;  // nullopt: the raw data ("before")
  bool raw_accel = false;
};

void add(Series& s, const cal::Quality& q) {
  s.range.push_back(q.after.range);
  s.sd.push_back(q.after.sd);
  s.heading.push_back(q.heading_rms_deg.value_or(std::nan("")));
}

// The true field in the frame of a calibrated accelerometer. Calibrated, it reads
// M a_true with M = G D: a magnitude calibration makes M orthogonal but cannot see its
// rotation part Q (the antisymmetric part of the misalignment, a few degrees here), which
// turns the whole sensor like a mounting error would. Headings are measured in that frame:
// the true field rotated by Q, the orthogonal polar factor of M (M = U S V^T, Q = U V^T).
std::vector<Eigen::Vector3d> in_accel_frame(const std::vector<Eigen::Vector3d>& true_mag, const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d q = svd.matrixU() * svd.matrixV().transpose();
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& v : true_mag) out.push_back(q * v);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 500;
  const std::vector<double> angles_deg = {0, 30, 60, 90};
  const std::vector<Row> rows = {
      {"raw (before)", std::nullopt},
      {"mcal6", cal::Method::magnitude6},
      {"ellipsoid9", cal::Method::ellipsoid9},
      {"ical6", cal::Method::ical6},
      {"ical9", cal::Method::ical9},
      {"ical12", cal::Method::ical12},
      {"combined", cal::Method::combined},
      {"ical6, raw accel", cal::Method::ical6, true},
      {"ical9, raw accel", cal::Method::ical9, true},
      {"ical12, raw accel", cal::Method::ical12, true},
  };
  const cal::PoseSet design = cal::icosahedron_pose_set();
  std::vector<Eigen::Matrix3d> poses;
  for (const cal::Pose& p : design.poses) poses.push_back(cal::sensor_to_level(p.up, p.heading_deg.value_or(0.0) * physiod::kRadPerDeg));

  physiod::Rng rng(kSeed);
  std::printf("# Magnetometer calibration: the seed's simulation study (seed 3.3.2, 3.4.1)\n\n");
  std::printf("%d runs per tolerance angle, %zu poses (12-pose icosahedron with the guided headings), seed %u; "
              "F = 50 uT, I = 60 deg; errors U(-10 %%, 10 %%) scale/misalignment, offsets U(-0.1, 0.1) of the "
              "magnitude; noise 0.5 %% x (1 + U(-0.1, 0.1)). Figures: median [90th percentile] over the runs; "
              "range and SD of |m_cal| / F, heading RMS error in degrees. Command: `%s %d`.\n\n",
              runs, poses.size(), kSeed, "build/release/bench/physiod_calibration_study", runs);
  for (const double angle : angles_deg) {
    std::vector<Series> series(rows.size());
    for (int run = 0; run < runs; ++run) {
      cal::SimulationSetup setup;
      setup.accel = cal::random_sensor_model(rng, 0.10, 0.1 * setup.reference.g_mps2);
      setup.mag = cal::random_sensor_model(rng, 0.10, 0.1 * setup.reference.field_uT);
      const double weight = 1.0 + rng.uniform(-0.1, 0.1);
      setup.accel_noise_fraction = setup.mag_noise_fraction = 0.005 * weight;
      setup.mag_frame = cal::rotation_xyz(angle * physiod::kRadPerDeg, angle * physiod::kRadPerDeg, angle * physiod::kRadPerDeg);
      setup.seed = kSeed + static_cast<std::uint32_t>(run) + 100000u * static_cast<std::uint32_t>(angle);
      const cal::SimulatedPoses sim = cal::simulate_poses(setup, poses);

      const cal::CalibrationResult accel = cal::calibrate_accelerometer(sim.observations, setup.reference);
      cal::Calibration raw_accel;
      raw_accel.sensor = cal::Sensor::accel;
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const Row& row = rows[k];
        if (!row.method) {
          // The raw data: magnitudes normalised by their mean, headings against the truth.
          std::vector<Eigen::Vector3d> raw_mag, up;
          for (const cal::Observation& o : sim.observations) raw_mag.push_back(o.mag), up.push_back(o.accel);
          cal::Calibration identity;
          const cal::Quality q = cal::magnitude_quality(raw_mag, identity, setup.reference.field_uT);
          series[k].range.push_back(q.before.range);
          series[k].sd.push_back(q.before.sd);
          series[k].heading.push_back(cal::heading_rms_deg(up, raw_mag, in_accel_frame(sim.true_mag_uT, setup.accel.d)));
          continue;
        }
        if (accel.status != cal::Status::ok) {
          ++series[k].failed;
          continue;
        }
        const cal::Calibration& a = row.raw_accel ? raw_accel : accel.calibration;
        const std::vector<Eigen::Vector3d> truth = in_accel_frame(sim.true_mag_uT, a.G * setup.accel.d);
        const cal::CalibrationResult r =
            cal::calibrate_magnetometer(sim.observations, a, setup.reference, row.method, &truth);
        if (r.status != cal::Status::ok) ++series[k].failed;
        if (r.status == cal::Status::ok || r.status == cal::Status::fallback) add(series[k], r.quality);
      }
    }
    std::printf("## Tolerance angle %.0f deg\n\n", angle);
    std::printf("| method | range | SD | heading RMS (deg) | not ok |\n|---|---|---|---|---|\n");
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Series& s = series[k];
      std::printf("| %s | %.4f [%.4f] | %.4f [%.4f] | %.2f [%.2f] | %d |\n", rows[k].name.c_str(), quantile(s.range, 0.5),
                  quantile(s.range, 0.9), quantile(s.sd, 0.5), quantile(s.sd, 0.9), quantile(s.heading, 0.5),
                  quantile(s.heading, 0.9), s.failed);
    }
    std::printf("\n");
  }
  return 0;
}
