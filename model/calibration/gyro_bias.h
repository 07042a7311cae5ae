// Gyroscope bias from the still moments of a calibration (rad/s): the sensor is at rest in
// every pose, so each pose's mean angular rate is the bias (plus the Earth's rotation,
// 7.3e-5 rad/s, below the bias of any MEMS gyroscope and not removed). The bias is the mean
// over the poses and its spread, the sample SD across the poses per axis, shows whether the
// bias was stable during the procedure (a warming sensor drifts).
#pragma once

#include <Eigen/Dense>
#include <span>
#include <string>

#include "model/calibration/calibration_types.h"

namespace physiod::calibration {

struct GyroBias {
  Status status = Status::invalid_input;
  std::string message;
  Eigen::Vector3d bias_rps = Eigen::Vector3d::Zero();    // mean of the poses' gyro means
  Eigen::Vector3d spread_rps = Eigen::Vector3d::Zero();  // SD across the poses (n - 1), per axis
  int n = 0;
};

// Refuses (too_few_observations) fewer than 2 observations: one pose gives no spread.
GyroBias estimate_gyro_bias(std::span<const Observation> obs);

}  // namespace physiod::calibration
