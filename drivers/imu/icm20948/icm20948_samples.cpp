// ICM-20948 data frames into counts and samples (icm20948_samples.h). Conversions:
// accelerometer LSB/g and gyroscope LSB/dps from the datasheet's sensitivity tables
// (DS-000189 section 3; g = standard gravity), temperature (TEMP_OUT - 0) / 333.87 + 21
// degC (TEMP_OUT's description), magnetometer 0.15 uT/LSB (AK09916 table 5) with its y
// and z axes turned onto the ICM's (ICM-20948 datasheet, "orientation of axes of
// sensitivity").
#include "drivers/imu/icm20948/icm20948_samples.h"

#include <algorithm>
#include <limits>

#include "model/common/units.h"

namespace physiod::drivers::imu {

namespace reg = icm20948;
namespace ak = ak09916;
using reg::Bank0;
using reg::value;

namespace {

// Offsets in the frame (register order from ACCEL_XOUT_H, see icm20948_samples.h).
constexpr std::size_t kAccelOffset = 0;
constexpr std::size_t kGyroOffset = value(Bank0::GYRO_XOUT_H) - value(Bank0::ACCEL_XOUT_H);
constexpr std::size_t kTempOffset = value(Bank0::TEMP_OUT_H) - value(Bank0::ACCEL_XOUT_H);
constexpr std::size_t kSt1Offset = kFrameSensorBytes;
constexpr std::size_t kHxOffset = kFrameSensorBytes + ak::value(ak::Register::HXL) - ak::value(ak::Register::ST1);
constexpr std::size_t kSt2Offset = kFrameSensorBytes + ak::value(ak::Register::ST2) - ak::value(ak::Register::ST1);

std::int16_t be16(const std::uint8_t* p) { return static_cast<std::int16_t>((p[0] << 8) | p[1]); }
std::int16_t le16(const std::uint8_t* p) { return static_cast<std::int16_t>((p[1] << 8) | p[0]); }

// An AK09916 count on the ICM's axis i (kAxisSignInIcmFrame). Its output range is
// -32752..32752 (AK09916 table 5), so the sign turn is exact for every measurement;
// -32768, which it never outputs, is clamped rather than overflowing.
std::int16_t mag_count_on_icm_axis(std::int16_t ak_count, std::size_t i) {
  const int turned = ak::kAxisSignInIcmFrame[i] * static_cast<int>(ak_count);
  return static_cast<std::int16_t>(std::clamp<int>(turned, std::numeric_limits<std::int16_t>::min(),
                                                   std::numeric_limits<std::int16_t>::max()));
}

}  // namespace

// The scale of the samples at these full scales: accelerometer g/LSB in standard gravity,
// gyroscope dps/LSB in rad/s (DS-000189 section 3.1/3.2 sensitivity tables), temperature
// (TEMP_OUT - RoomTemp_Offset) / Temp_Sensitivity + 21 degC (TEMP_OUT's description),
// magnetometer 0.15 uT/LSB (AK09916 table 5).
ImuScale sample_scale(reg::AccelFs accel_fs, reg::GyroFs gyro_fs) {
  ImuScale sc;
  sc.accel_fs_code = value(accel_fs);
  sc.gyro_fs_code = value(gyro_fs);
  sc.accel_mps2_per_count = kStandardGravity_mps2 / reg::accel_sensitivity_lsb_per_g(accel_fs);
  sc.gyro_rps_per_count = kRadPerDeg / reg::gyro_sensitivity_lsb_per_dps(gyro_fs);
  sc.mag_uT_per_count = ak::kScale_uT_per_lsb;
  sc.temp_c_per_count = 1.0 / reg::kTempSensitivityLsbPerDegC;
  sc.temp_offset_c = reg::kTempReference_c - reg::kTempRoomOffsetLsb / reg::kTempSensitivityLsbPerDegC;
  return sc;
}

Icm20948Frame parse_frame(std::span<const std::uint8_t> frame) {
  const std::uint8_t* f = frame.data();
  Icm20948Frame out;
  for (std::size_t i = 0; i < 3; ++i) {
    out.counts.accel[i] = be16(f + kAccelOffset + 2 * i);
    out.counts.gyro[i] = be16(f + kGyroOffset + 2 * i);
  }
  out.counts.temp = be16(f + kTempOffset);
  if (frame.size() < kFrameSensorBytes + kFrameMagBytes) return out;
  const std::uint8_t st1 = f[kSt1Offset];
  const std::uint8_t st2 = f[kSt2Offset];
  for (std::size_t i = 0; i < 3; ++i) out.counts.mag[i] = mag_count_on_icm_axis(le16(f + kHxOffset + 2 * i), i);
  out.mag_fresh = (st1 & ak::value(ak::St1::DRDY)) != 0;
  out.mag_overrun = (st1 & ak::value(ak::St1::DOR)) != 0;
  out.mag_overflow = (st2 & ak::value(ak::St2::HOFL)) != 0;
  return out;
}

ImuSample make_sample(const Icm20948Frame& frame, std::int64_t t_ns, std::uint64_t sequence, const ImuScale& scale) {
  ImuSample s;
  s.t_ns = t_ns;
  s.sequence = sequence;
  s.counts = frame.counts;
  s.scale = scale;
  s.mag_fresh = frame.mag_fresh;
  s.mag_overflow = frame.mag_overflow;
  set_si_from_counts(s);
  return s;
}

}  // namespace physiod::drivers::imu
