// The guided calibration on the live IMU (daemon/calibration_run.h), fed samples of a sensor
// held still in each target pose, with known errors: its reports (5 a second of sample
// time, and at each event), the coach's commands and their refusals, finish's two
// calibrations against the truth; and the simulated hand's error file
// (daemon/simulated_hand.h).
#include "daemon/calibration_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "daemon/simulated_hand.h"
#include "model/calibration/pose_set.h"
#include "model/common/units.h"

namespace physiod::daemon {
namespace {

constexpr double kRateHz = 1125.0;
constexpr double kField_uT = 50.0;
constexpr double kDipDeg = 60.0;

// What a sensor with errors raw = D v + b reads at rest in the pose (up, heading).
drivers::imu::ImuSample sample_at(double t_s, const Eigen::Vector3d& up, double heading_deg,
                                  const SimulatedSensorErrors& e) {
  const Eigen::Matrix3d r = calibration::sensor_to_level(up, heading_deg * kRadPerDeg);
  drivers::imu::ImuSample s;
  s.t_ns = std::llround(t_s * 1e9);
  s.accel_mps2 = e.accel.d * (kStandardGravity_mps2 * up) + e.accel.b;
  s.mag_uT = e.mag.d * (kField_uT * calibration::field_direction_in_sensor(r, kDipDeg * kRadPerDeg)) + e.mag.b;
  return s;
}

SimulatedSensorErrors errors() {
  SimulatedSensorErrors e;
  e.accel.d << 1.02, 0.01, 0.0, 0.01, 0.98, 0.005, 0.0, 0.005, 1.01;
  e.accel.b << 0.2, -0.1, 0.15;
  e.mag.d << 1.05, 0.03, 0.0, 0.03, 0.95, 0.02, 0.0, 0.02, 1.0;
  e.mag.b << 15.0, -10.0, 20.0;
  return e;
}

calibration::GuidedOptions options() {
  calibration::GuidedOptions o;
  o.reference = {kStandardGravity_mps2, kField_uT, kDipDeg * kRadPerDeg};
  o.accel_raw_units = "m/s^2";
  o.mag_raw_units = "uT";
  return o;
}

class CalibrationRunTest : public ::testing::Test {
 protected:
  // Holds the current target for `seconds` of samples; publishes as the pipeline does
  // (once per 20-ms step).
  void hold_target(double seconds) {
    const api::ProcedureStatus now = *run_.status().procedure;
    const Eigen::Vector3d up = now.progress.target_up;
    const double heading = now.progress.target_heading_deg.value_or(0.0);
    const int n = static_cast<int>(seconds * kRateHz);
    for (int i = 0; i < n; ++i) {
      run_.feed(sample_at(t_s_, up, heading, errors_));
      t_s_ += 1.0 / kRateHz;
      if (i % 22 == 0) run_.publish_due();
    }
    run_.publish_due();
  }

  std::vector<api::ProcedureStatus> reports_;
  CalibrationRun run_{[this](const api::ProcedureStatus& s) { reports_.push_back(s); }};
  SimulatedSensorErrors errors_ = errors();
  double t_s_ = 100.0;
};

TEST_F(CalibrationRunTest, TwelveHeldPosesGiveTheCalibrationOfTheErrors) {
  EXPECT_EQ(run_.status().outcome, api::Outcome::not_found);
  EXPECT_EQ(run_.command(api::ProcedureCommand::skip, std::nullopt).outcome, api::Outcome::conflict);
  EXPECT_FALSE(run_.finish());
  ASSERT_EQ(run_.start(options(), {}).outcome, api::Outcome::created);
  EXPECT_TRUE(run_.running());
  EXPECT_EQ(run_.start(options(), {}).outcome, api::Outcome::conflict);
  EXPECT_EQ(run_.command(api::ProcedureCommand::retry, 13).outcome, api::Outcome::unprocessable);
  EXPECT_EQ(run_.command(api::ProcedureCommand::retry, 0).outcome, api::Outcome::unprocessable);
  run_.publish_due();
  ASSERT_EQ(reports_.size(), 1u) << "the start, at once";

  for (int pose = 0; pose < 12; ++pose) {
    ASSERT_EQ(run_.status().procedure->progress.pose, pose);
    reports_.clear();
    hold_target(3.5);  // the 1-s window fills, then the 2-s hold
    // 5 a second, and the events (an acceptance, the next target) at once.
    EXPECT_GE(reports_.size(), 15u);
    EXPECT_LE(reports_.size(), 3.5 * 5 + 4);
    EXPECT_EQ(run_.status().procedure->progress.accepted, pose + 1);
  }
  hold_target(0.1);
  const api::ProcedureStatus done = *run_.status().procedure;
  ASSERT_EQ(done.progress.state, calibration::ProcedureState::done) << done.progress.message;
  ASSERT_TRUE(done.progress.accel && done.progress.mag);
  const Eigen::Matrix3d ga_true = errors_.accel.d.inverse(), gm_true = errors_.mag.d.inverse();
  EXPECT_LT((done.progress.accel->calibration.G - ga_true).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((done.progress.accel->calibration.o + ga_true * errors_.accel.b).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((done.progress.mag->calibration.G - gm_true).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((done.progress.mag->calibration.o + gm_true * errors_.mag.b).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(done.progress.accel->calibration.raw_units, "m/s^2");
  EXPECT_EQ(done.progress.mag->calibration.raw_units, "uT");
  EXPECT_TRUE(done.progress.accel->quality.accepted);
  EXPECT_TRUE(done.progress.mag->quality.accepted);

  // finish keeps the computed results; stored() ends the procedure.
  const std::optional<api::ProcedureStatus> finished = run_.finish();
  ASSERT_TRUE(finished);
  EXPECT_EQ(finished->progress.accel->calibration.G, done.progress.accel->calibration.G);
  const api::ProcedureStatus stored = run_.stored({{7, "2026-12-18T12:00:00Z", false, "{}"}});
  EXPECT_EQ(stored.run, api::ProcedureRun::stored);
  EXPECT_FALSE(run_.running());
  EXPECT_EQ(run_.status().procedure->stored.at(0).id, 7);
  EXPECT_EQ(run_.command(api::ProcedureCommand::cancel, std::nullopt).outcome, api::Outcome::conflict);
  reports_.clear();
  run_.publish_due();
  ASSERT_EQ(reports_.size(), 1u);
  EXPECT_EQ(reports_[0].run, api::ProcedureRun::stored);
  hold_target(0.5);  // nothing runs: nothing to report
  EXPECT_EQ(reports_.size(), 1u);
}

TEST_F(CalibrationRunTest, SkipRetryAndCancel) {
  ASSERT_EQ(run_.start(options(), {}).outcome, api::Outcome::created);
  api::ProcedureReply r = run_.command(api::ProcedureCommand::skip, std::nullopt);
  ASSERT_EQ(r.outcome, api::Outcome::ok);
  EXPECT_EQ(r.procedure->progress.pose, 1);
  EXPECT_EQ(r.procedure->progress.skipped, 1);
  EXPECT_EQ(r.procedure->progress.last_event.kind, calibration::EventKind::pose_skipped);
  r = run_.command(api::ProcedureCommand::retry, 1);
  ASSERT_EQ(r.outcome, api::Outcome::ok);
  EXPECT_EQ(r.procedure->progress.pose, 0);
  EXPECT_EQ(r.procedure->progress.skipped, 0);
  hold_target(3.5);
  EXPECT_EQ(run_.status().procedure->progress.accepted, 1);
  // Too few poses: finish says why and the procedure stays.
  const std::optional<api::ProcedureStatus> early = run_.finish();
  ASSERT_TRUE(early);
  EXPECT_NE(early->progress.state, calibration::ProcedureState::done);
  EXPECT_TRUE(run_.running());
  r = run_.command(api::ProcedureCommand::cancel, std::nullopt);
  ASSERT_EQ(r.outcome, api::Outcome::ok);
  EXPECT_EQ(r.procedure->run, api::ProcedureRun::cancelled);
  EXPECT_FALSE(run_.running());
  EXPECT_EQ(run_.start(options(), {}).outcome, api::Outcome::created) << "a new one after the cancel";
}

TEST(SimulatedSensorErrors, TheFileIsReadWithItsChecks) {
  const auto e = parse_sensor_errors(R"({"accel":{"D":[[1.02,0,0],[0,0.98,0],[0,0,1]],"b":[0.2,0,0]},"mag":{"b":[10,0,0]}})");
  ASSERT_TRUE(std::holds_alternative<SimulatedSensorErrors>(e));
  EXPECT_DOUBLE_EQ(std::get<SimulatedSensorErrors>(e).accel.d(0, 0), 1.02);
  EXPECT_DOUBLE_EQ(std::get<SimulatedSensorErrors>(e).mag.b(0), 10.0);
  EXPECT_TRUE(std::get<SimulatedSensorErrors>(e).mag.d.isIdentity()) << "left out: identity";
  for (const char* bad : {"[1]", R"({"gyro":{}})", R"({"accel":{"D":[[0,0,0],[0,1,0],[0,0,1]]}})",
                          R"({"accel":{"D":[[1,0],[0,1]]}})", R"({"mag":{"b":[1,2]}})", R"({"mag":{"c":[1,2,3]}})"}) {
    const auto r = parse_sensor_errors(bad);
    EXPECT_TRUE(std::holds_alternative<std::string>(r)) << bad;
  }
  EXPECT_EQ(std::get<std::string>(read_sensor_errors("/nonexistent/physiod-errors.json")), "cannot be read");
}

TEST(SimulatedHand, AHeldPoseReadsGravityAndTheFieldWithTheErrors) {
  SimulatedHand hand(errors());
  int ankle_calls = 0;
  const drivers::imu::MotionTrajectory motion = hand.wear([&ankle_calls](double) {
    ++ankle_calls;
    return drivers::imu::MotionState{};
  });
  motion(0.0);
  EXPECT_EQ(ankle_calls, 1);
  const Eigen::Vector3d up = Eigen::Vector3d(0.3, -0.2, 0.93).normalized();
  hand.hold(api::SimulatedPose{up, 70.0});
  const drivers::imu::MotionState s = motion(1.0);
  EXPECT_EQ(ankle_calls, 1) << "held: the ankle is not worn";
  const SimulatedSensorErrors e = errors();
  const Eigen::Vector3d a = e.accel.d.inverse() * (s.specific_force_mps2 - e.accel.b);
  const Eigen::Vector3d m = e.mag.d.inverse() * (s.field_uT - e.mag.b);
  EXPECT_NEAR((a - kStandardGravity_mps2 * up).norm(), 0.0, 1e-9);
  EXPECT_NEAR(m.norm(), kField_uT, 1e-9);
  EXPECT_NEAR(std::asin(-up.dot(m) / m.norm()) * kDegPerRad, kDipDeg, 1e-9);  // the dip below the horizon
  const std::optional<double> heading = calibration::heading_from_vectors(a, m);
  ASSERT_TRUE(heading);
  EXPECT_NEAR(*heading * kDegPerRad, 70.0, 1e-6);
  hand.hold(std::nullopt);
  motion(2.0);
  EXPECT_EQ(ankle_calls, 2);
}

}  // namespace
}  // namespace physiod::daemon
