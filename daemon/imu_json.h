// JSON forms of the IMU's samples, states and detected phases: the lines of
// `physio imu-read` and the "imu", "status", "stride" and "phase" WebSocket frames (DESIGN.md), in
// one place. Units as in the names; numbers rounded to what the sensor resolves (accel
// 0.1 mm/s^2, gyro 10 urad/s, field 0.01 uT, temperature 0.01 degC, time 1 us).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "drivers/device_state.h"
#include "drivers/imu/imu_sample.h"
#include "model/phase/phase_detector.h"

namespace physiod::daemon {

// {"class":"imu","t_s":..,"seq":..,"accel_mps2":[x,y,z],"gyro_rps":[..],"mag_uT":[..],
//  "mag_fresh":..,"temp_c":..}; t_s: the sample's time on the session clock.
nlohmann::ordered_json imu_sample_json(double t_s, const drivers::imu::ImuSample& s);

// {"class":"status","device":DEVICE,"event":"state","state":..,"message":..}: a device's
// ("imu", "gas") state change.
nlohmann::ordered_json device_status_json(const std::string& device, drivers::DeviceState state,
                                          const std::string& message);

// {"class":"stride","t_s":..,"start_s":..,"dz_m":..,"length_m":..,"stride_class":..}: a
// stride the phase detector found, t_s its end.
nlohmann::ordered_json stride_json(const phase::StrideEvent& s);

// {"class":"phase","t_s":..,"phase":..,"from":..,"since_s":..,"confidence":..}: a change
// decided at t_s (from t0), the new phase having begun at since_s.
nlohmann::ordered_json phase_change_json(double t_s, double since_s, ExercisePhase from, ExercisePhase to,
                                         double confidence);

// v rounded to 1/scale.
double rounded(double v, double scale);

}  // namespace physiod::daemon
