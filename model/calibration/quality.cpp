// Quality figures of a calibration (see the header for the definitions).
#include "model/calibration/quality.h"


#include "model/common/units.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace physiod::calibration {

namespace {

// The p-quantile by linear interpolation between the order statistics (Hyndman and Fan
// 1996, type 7): position (n - 1) p in the sorted values, counted from 0.
double quantile_type7(const std::vector<double>& sorted, double p) {
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

Eigen::Vector3d horizontal(const Eigen::Vector3d& v, const Eigen::Vector3d& up) { return v - v.dot(up) * up; }

}  // namespace

ScaledLeastSquares scaled_least_squares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y) {
  ScaledLeastSquares out;
  const Eigen::VectorXd norms = x.colwise().norm().transpose();
  Eigen::VectorXd inv_scale(x.cols());
  bool zero_column = false;
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    zero_column = zero_column || !(norms(j) > 0.0);
    inv_scale(j) = norms(j) > 0.0 ? 1.0 / norms(j) : 1.0;
  }
  const Eigen::MatrixXd scaled = x * inv_scale.asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  // A tall matrix has min(rows, cols) singular values: a wide one is rank deficient.
  const bool full_rank = x.rows() >= x.cols() && s.size() > 0 && s(s.size() - 1) > 0.0;
  out.condition_number =
      zero_column || !full_rank ? std::numeric_limits<double>::infinity() : s(0) / s(s.size() - 1);
  out.x = inv_scale.asDiagonal() * svd.solve(y);
  return out;
}

double scaled_condition_number(const Eigen::MatrixXd& x) {
  return scaled_least_squares(x, Eigen::VectorXd::Zero(x.rows())).condition_number;
}

double direction_spread(std::span<const Eigen::Vector3d> v) {
  if (v.empty()) return 0.0;
  Eigen::MatrixXd u(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double len = v[i].norm();
    u.row(static_cast<Eigen::Index>(i)) = len > 0.0 ? Eigen::RowVector3d(v[i].transpose() / len) : Eigen::RowVector3d::Zero();
  }
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(u).singularValues();
  return s.size() < 3 ? 0.0 : s(2) / std::sqrt(static_cast<double>(v.size()));
}

MagnitudeStats magnitude_stats(std::span<const double> h) {
  MagnitudeStats s;
  s.n = static_cast<int>(h.size());
  if (h.empty()) return s;
  std::vector<double> sorted(h.begin(), h.end());
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(h.size());
  double sum = 0.0;
  for (const double v : h) sum += v;
  s.mean = sum / n;
  double ss = 0.0, abs_dev = 0.0, abs_one = 0.0;
  for (const double v : h) {
    ss += (v - s.mean) * (v - s.mean);
    abs_dev += std::abs(v - s.mean);
    abs_one += std::abs(v - 1.0);
  }
  s.max = sorted.back();
  s.min = sorted.front();
  s.range = s.max - s.min;
  s.sd = h.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0;
  s.quartile_difference = quantile_type7(sorted, 0.75) - quantile_type7(sorted, 0.25);
  s.mad = abs_dev / n;
  s.mav = abs_one / n;
  return s;
}

double measured_dip_rad(const Eigen::Vector3d& accel_calibrated, const Eigen::Vector3d& mag_calibrated) {
  const double denom = accel_calibrated.norm() * mag_calibrated.norm();
  if (!(denom > 0.0)) return 0.0;
  // Clamped: rounding can put |cos| a hair above 1 for a vertical field.
  return std::asin(std::clamp(-accel_calibrated.dot(mag_calibrated) / denom, -1.0, 1.0));
}

InclinationErrors inclination_errors(std::span<const Eigen::Vector3d> accel_calibrated,
                                     std::span<const Eigen::Vector3d> mag_calibrated, double reference_inclination_rad) {
  InclinationErrors e;
  const std::size_t n = std::min(accel_calibrated.size(), mag_calibrated.size());
  if (n == 0) return e;
  double sum = 0.0, ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double err_deg = (measured_dip_rad(accel_calibrated[i], mag_calibrated[i]) - reference_inclination_rad) * kDegPerRad;
    sum += err_deg;
    ss += err_deg * err_deg;
  }
  e.mean_deg = sum / static_cast<double>(n);
  e.rms_deg = std::sqrt(ss / static_cast<double>(n));
  return e;
}

double heading_error_rad(const Eigen::Vector3d& accel_calibrated, const Eigen::Vector3d& mag_calibrated,
                         const Eigen::Vector3d& mag_true) {
  const double an = accel_calibrated.norm();
  if (!(an > 0.0)) return 0.0;
  const Eigen::Vector3d up = accel_calibrated / an;
  const Eigen::Vector3d hc = horizontal(mag_calibrated, up), ht = horizontal(mag_true, up);
  if (!(hc.norm() > 0.0) || !(ht.norm() > 0.0)) return 0.0;
  return std::atan2(up.dot(ht.cross(hc)), ht.dot(hc));
}

double heading_rms_deg(std::span<const Eigen::Vector3d> accel_calibrated, std::span<const Eigen::Vector3d> mag_calibrated,
                       std::span<const Eigen::Vector3d> mag_true) {
  const std::size_t n = std::min({accel_calibrated.size(), mag_calibrated.size(), mag_true.size()});
  if (n == 0) return 0.0;
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = heading_error_rad(accel_calibrated[i], mag_calibrated[i], mag_true[i]);
    ss += e * e;
  }
  return std::sqrt(ss / static_cast<double>(n)) * kDegPerRad;
}

Quality magnitude_quality(std::span<const Eigen::Vector3d> raw, const Calibration& calibration,
                          double reference_magnitude) {
  Quality q;
  if (raw.empty()) return q;
  const double n = static_cast<double>(raw.size());
  std::vector<double> raw_norm(raw.size()), after(raw.size());
  double raw_sum = 0.0, ss = 0.0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    raw_norm[i] = raw[i].norm();
    raw_sum += raw_norm[i];
    const double cal_norm = calibration.apply(raw[i]).norm();
    after[i] = cal_norm / reference_magnitude;
    ss += (cal_norm - reference_magnitude) * (cal_norm - reference_magnitude);
  }
  const double raw_mean = raw_sum / n;
  if (raw_mean > 0.0)
    for (double& v : raw_norm) v /= raw_mean;
  q.before = magnitude_stats(raw_norm);
  q.after = magnitude_stats(after);
  q.residual_rms = std::sqrt(ss / n);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(calibration.G);
  if (lu.isInvertible()) {
    const Eigen::Vector3d centre = -lu.solve(calibration.o);
    double sum = 0.0;
    for (const Eigen::Vector3d& v : raw) sum += (v - centre).norm();
    q.raw_field_mean = sum / n;
  }
  return q;
}

}  // namespace physiod::calibration
