// The IMU calibration a session runs with: the newest stored one of each sensor that the
// driver's samples can take, or identity with a warning naming why; applied to the
// accelerometer and magnetometer only; recorded so that a replay applies the same numbers.
#include "daemon/session/calibration_in_use.h"

#include <gtest/gtest.h>

#include <string>

#include "api/json_text.h"

namespace physiod::daemon::session {
namespace {

// A Calibration JSON (api/calibration_json.h) with what applying it reads.
std::string calibration_text(const std::string& sensor, const std::string& method, const std::string& raw_units,
                             bool accepted = true) {
  return R"({"sensor":")" + sensor + R"(","method":")" + method +
         R"(","status":"ok","G":[[1.02,0.001,0],[0,0.98,0],[0,0,1.0000000000000002]],"o":[0.1,-0.2,0.05],)" +
         R"("convention":"v_cal = G*v_raw + o","units":{"raw":")" + raw_units + R"(","calibrated":"x"},)" +
         R"("quality":{"accepted":)" + (accepted ? "true" : "false") + "}}";
}

drivers::imu::ImuSample a_sample() {
  drivers::imu::ImuSample s;
  s.accel_mps2 = {0.5, -9.7, 1.25};
  s.gyro_rps = {0.01, 0.02, -0.03};
  s.mag_uT = {20.0, -5.0, 40.0};
  s.counts.accel = {100, -2000, 250};
  s.t_ns = 123456789;
  return s;
}

TEST(CalibrationInUse, NoneStoredIsIdentityWithAWarningPerSensor) {
  const CalibrationChoice c = choose_calibration(std::nullopt, std::nullopt);
  EXPECT_FALSE(c.in_use.accel);
  EXPECT_FALSE(c.in_use.mag);
  ASSERT_EQ(c.warnings.size(), 2u);
  EXPECT_EQ(c.warnings[0], "no accelerometer calibration is active: the accelerometer's raw values are used (identity)");
  EXPECT_NE(c.warnings[1].find("no magnetometer calibration is active"), std::string::npos);
  EXPECT_TRUE(c.record["accel"].is_null());
  EXPECT_TRUE(c.record["mag"].is_null());
  const drivers::imu::ImuSample s = a_sample();
  EXPECT_EQ(c.in_use.apply(s).accel_mps2, s.accel_mps2);
}

// v_cal = G v_raw + o on the accelerometer; the gyroscope, the counts and the time as they
// were; and the record brings back the same doubles, bit for bit.
TEST(CalibrationInUse, AnAccelerometerCalibrationIsAppliedAndRecordedExactly) {
  const CalibrationChoice c =
      choose_calibration(OfferedCalibration{7, calibration_text("accel", "accel9", "m/s^2")}, std::nullopt);
  ASSERT_TRUE(c.in_use.accel);
  EXPECT_FALSE(c.in_use.mag);
  EXPECT_EQ(c.warnings.size(), 1u);  // the magnetometer's
  EXPECT_EQ(c.record["accel"]["id"], 7);
  const drivers::imu::ImuSample raw = a_sample();
  const drivers::imu::ImuSample cal = c.in_use.apply(raw);
  EXPECT_DOUBLE_EQ(cal.accel_mps2.x(), 1.02 * 0.5 + 0.001 * -9.7 + 0.1);
  EXPECT_DOUBLE_EQ(cal.accel_mps2.y(), 0.98 * -9.7 - 0.2);
  EXPECT_EQ(cal.gyro_rps, raw.gyro_rps);
  EXPECT_EQ(cal.mag_uT, raw.mag_uT);
  EXPECT_EQ(cal.counts, raw.counts);
  EXPECT_EQ(cal.t_ns, raw.t_ns);

  const CalibrationInUse back = calibration_from_record(api::json_text(c.record));
  ASSERT_TRUE(back.accel);
  EXPECT_EQ(back.accel->G, c.in_use.accel->G);  // 1.0000000000000002 included
  EXPECT_EQ(back.accel->o, c.in_use.accel->o);
  EXPECT_EQ(back.apply(raw).accel_mps2, cal.accel_mps2);
  EXPECT_FALSE(back.mag);
}

// What the samples cannot take is refused, each with its reason, and identity used.
TEST(CalibrationInUse, ACalibrationForOtherUnitsOrRefusedOrUnreadableIsNotUsed) {
  CalibrationChoice c = choose_calibration(OfferedCalibration{3, calibration_text("accel", "accel9", "g")},
                                           OfferedCalibration{4, calibration_text("mag", "mcal9", "counts")});
  EXPECT_FALSE(c.in_use.accel);
  EXPECT_FALSE(c.in_use.mag);
  ASSERT_EQ(c.warnings.size(), 2u);
  EXPECT_EQ(c.warnings[0], "accelerometer calibration 3 was made on g, the samples are in m/s^2: the "
                           "accelerometer's raw values are used (identity)");
  EXPECT_NE(c.warnings[1].find("made on counts, the samples are in uT"), std::string::npos);

  c = choose_calibration(OfferedCalibration{5, calibration_text("accel", "accel9", "m/s^2", false)},
                         OfferedCalibration{6, "{\"sensor\":\"mag\""});
  EXPECT_FALSE(c.in_use.accel);
  EXPECT_FALSE(c.in_use.mag);
  EXPECT_NE(c.warnings[0].find("calibration 5 failed its acceptance check"), std::string::npos);
  EXPECT_NE(c.warnings[1].find("calibration 6 cannot be read (not JSON"), std::string::npos) << c.warnings[1];
  EXPECT_TRUE(c.record["accel"].is_null());
}

}  // namespace
}  // namespace physiod::daemon::session
