// JSON forms of the IMU's samples, states and phases (see imu_json.h).
#include "daemon/imu_json.h"

#include <cmath>

namespace physiod::daemon {

namespace {

using json = nlohmann::ordered_json;  // "class" first, as gpsd writes its objects

json vec(const Eigen::Vector3d& v, double scale) {
  return json::array({rounded(v.x(), scale), rounded(v.y(), scale), rounded(v.z(), scale)});
}

}  // namespace

double rounded(double v, double scale) { return std::round(v * scale) / scale; }

json imu_sample_json(double t_s, const drivers::imu::ImuSample& s) {
  return json{{"class", "imu"},
              {"t_s", rounded(t_s, 1e6)},
              {"seq", s.sequence},
              {"accel_mps2", vec(s.accel_mps2, 1e4)},
              {"gyro_rps", vec(s.gyro_rps, 1e5)},
              {"mag_uT", vec(s.mag_uT, 1e2)},
              {"mag_fresh", s.mag_fresh},
              {"temp_c", rounded(s.temp_c, 1e2)}};
}

json device_status_json(const std::string& device, drivers::DeviceState state, const std::string& message) {
  return json{{"class", "status"}, {"device", device}, {"event", "state"}, {"state", drivers::to_string(state)},
              {"message", message}};
}

json stride_json(const phase::StrideEvent& s) {
  return json{{"class", "stride"},
              {"t_s", rounded(s.t_end_s, 1e3)},
              {"start_s", rounded(s.t_start_s, 1e3)},
              {"dz_m", rounded(s.dz_m, 1e3)},
              {"length_m", rounded(s.length_m, 1e3)},
              {"stride_class", phase::to_string(s.stride_class)}};
}

json phase_change_json(double t_s, double since_s, ExercisePhase from, ExercisePhase to,
                       double confidence) {
  return json{{"class", "phase"},
              {"t_s", rounded(t_s, 1e3)},
              {"phase", physiod::to_string(to)},
              {"from", physiod::to_string(from)},
              {"since_s", rounded(since_s, 1e3)},
              {"confidence", rounded(confidence, 1e3)}};
}

}  // namespace physiod::daemon
