// Gyroscope bias and its stability from the still poses (see the header).
#include "model/calibration/gyro_bias.h"

#include <cmath>

namespace physiod::calibration {

GyroBias estimate_gyro_bias(std::span<const Observation> obs) {
  GyroBias g;
  g.n = static_cast<int>(obs.size());
  if (obs.size() < 2) {
    g.status = Status::too_few_observations;
    g.message = std::to_string(obs.size()) + " poses given, the gyro bias and its spread need at least 2";
    return g;
  }
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (!obs[i].gyro.allFinite()) {
      g.status = Status::invalid_input;
      g.message = "observation " + std::to_string(i) + " has a NaN or infinite angular rate";
      return g;
    }
    g.bias_rps += obs[i].gyro;
  }
  const double n = static_cast<double>(obs.size());
  g.bias_rps /= n;
  Eigen::Vector3d ss = Eigen::Vector3d::Zero();
  for (const Observation& o : obs) ss += (o.gyro - g.bias_rps).cwiseAbs2();
  g.spread_rps = (ss / (n - 1.0)).cwiseSqrt();
  g.status = Status::ok;
  return g;
}

}  // namespace physiod::calibration
