// The guided calibration on the live IMU (issue 15): one procedure at a time
// (model/calibration/guided_procedure.h), fed the raw IMU samples (before any calibration)
// by the session pipeline's thread, between sessions, and driven by the coach over REST
// from the server's backend thread (daemon_backend.h): start, skip, retry, cancel, and
// finish, which computes the two calibrations for the backend to store.
//
// Where the procedure stands is published (the watch's "calibration" frames) from the
// pipeline's thread only: every kReportPeriod_s of sample time while it runs, at once when
// its state changes or a new event comes (a pose accepted or refused), and after each
// command (publish_due() is called at every pipeline step, samples or not).
// Thread-safe: one mutex guards the procedure; a call holds it for one feed or command.
#pragma once

#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "api/backend.h"
#include "drivers/imu/imu_sample.h"
#include "model/calibration/guided_procedure.h"

namespace physiod::daemon {

class CalibrationRun {
 public:
  using Publish = std::function<void(const api::ProcedureStatus&)>;
  explicit CalibrationRun(Publish publish) : publish_(std::move(publish)) {}

  // 5 reports a second: a hold of 2 s fills its progress bar in ten steps on the phone.
  static constexpr double kReportPeriod_s = 0.2;

  // The backend's (the caller checks that no session runs).
  api::ProcedureReply start(calibration::GuidedOptions options, api::CalibrationReference reference);
  api::ProcedureReply status() const;
  bool running() const;
  // skip, retry (pose from 1) and cancel; finish is finish() and stored() below.
  api::ProcedureReply command(api::ProcedureCommand command, std::optional<int> pose);
  // Computes the calibrations (if the procedure has not already: all poses taken) with
  // the poses taken so far; none when no procedure runs. The procedure stays until stored().
  std::optional<api::ProcedureStatus> finish();
  // The backend stored what finish() computed: the procedure ends, its last state "stored".
  api::ProcedureStatus stored(std::vector<api::CalibrationView> views);

  // The pipeline's thread's.
  void feed(const drivers::imu::ImuSample& sample);
  void publish_due();

 private:
  const Publish publish_;
  mutable std::mutex mutex_;  // guards what follows
  std::optional<calibration::GuidedProcedure> procedure_;
  std::optional<api::ProcedureStatus> status_;  // the latest; none before the first start
  bool due_ = false;                            // to publish at the next publish_due()
  double last_report_s_ = -1e300;               // sample time of the last periodic report
  double last_sample_s_ = 0.0;
};

}  // namespace physiod::daemon
