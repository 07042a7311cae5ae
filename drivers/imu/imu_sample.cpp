// Counts to SI units for drivers::imu::ImuSample (imu_sample.h): the single conversion
// the driver's sample path and a replay of stored counts both run.
#include "drivers/imu/imu_sample.h"

namespace physiod::drivers::imu {

ImuSi to_si(const ImuCounts& counts, const ImuScale& scale) {
  ImuSi si;
  for (int i = 0; i < 3; ++i) {
    si.accel_mps2[i] = static_cast<double>(counts.accel[i]) * scale.accel_mps2_per_count;
    si.gyro_rps[i] = static_cast<double>(counts.gyro[i]) * scale.gyro_rps_per_count;
    si.mag_uT[i] = static_cast<double>(counts.mag[i]) * scale.mag_uT_per_count;
  }
  si.temp_c = scale.temp_offset_c + static_cast<double>(counts.temp) * scale.temp_c_per_count;
  return si;
}

void set_si_from_counts(ImuSample& s) {
  const ImuSi si = to_si(s.counts, s.scale);
  s.accel_mps2 = si.accel_mps2;
  s.gyro_rps = si.gyro_rps;
  s.mag_uT = si.mag_uT;
  s.temp_c = si.temp_c;
}

}  // namespace physiod::drivers::imu
