// The guided calibration on the live IMU (see calibration_run.h).
#include "daemon/calibration_run.h"

#include <stdexcept>

namespace physiod::daemon {
namespace {

using api::Outcome;
using api::ProcedureReply;

std::string where(const calibration::Progress& p) {
  return p.pose >= 0 ? "at pose " + std::to_string(p.pose + 1) + " of " + std::to_string(p.total)
                     : std::string(calibration::to_string(p.state));
}

}  // namespace

ProcedureReply CalibrationRun::start(calibration::GuidedOptions options, api::CalibrationReference reference) {
  std::lock_guard lock(mutex_);
  if (procedure_)
    return {Outcome::conflict,
            "a calibration is running (" + where(procedure_->progress()) + "): finish or cancel it first", {}};
  procedure_.emplace(std::move(options));
  status_ = api::ProcedureStatus{api::ProcedureRun::running, procedure_->progress(), std::move(reference), {}};
  due_ = true;
  return {Outcome::created, "", status_};
}

ProcedureReply CalibrationRun::status() const {
  std::lock_guard lock(mutex_);
  if (!status_) return {Outcome::not_found, "no calibration has run since physiod started", {}};
  return {Outcome::ok, "", status_};
}

bool CalibrationRun::running() const {
  std::lock_guard lock(mutex_);
  return procedure_.has_value();
}

ProcedureReply CalibrationRun::command(api::ProcedureCommand command, std::optional<int> pose) {
  std::lock_guard lock(mutex_);
  if (!procedure_) return {Outcome::conflict, "no calibration is running: start one (POST /api/v1/calibrations)", {}};
  switch (command) {
    case api::ProcedureCommand::skip: status_->progress = procedure_->skip(); break;
    case api::ProcedureCommand::retry: {
      const int total = procedure_->progress().total;
      if (!pose || *pose < 1 || *pose > total)
        return {Outcome::unprocessable, "pose must be from 1 to " + std::to_string(total), {}};
      status_->progress = procedure_->retry(*pose - 1);
      break;
    }
    case api::ProcedureCommand::cancel:
      procedure_.reset();
      status_->run = api::ProcedureRun::cancelled;
      break;
    case api::ProcedureCommand::finish:
      throw std::logic_error("CalibrationRun::command: finish is finish() and stored()");
  }
  due_ = true;
  return {Outcome::ok, "", status_};
}

std::optional<api::ProcedureStatus> CalibrationRun::finish() {
  std::lock_guard lock(mutex_);
  if (!procedure_) return std::nullopt;
  const calibration::ProcedureState s = procedure_->progress().state;
  if (s != calibration::ProcedureState::done) status_->progress = procedure_->finish();
  due_ = true;
  return status_;
}

api::ProcedureStatus CalibrationRun::stored(std::vector<api::CalibrationView> views) {
  std::lock_guard lock(mutex_);
  procedure_.reset();
  status_->run = api::ProcedureRun::stored;
  status_->stored = std::move(views);
  due_ = true;
  return *status_;
}

void CalibrationRun::feed(const drivers::imu::ImuSample& sample) {
  std::lock_guard lock(mutex_);
  if (!procedure_ || sample.mag_overflow) return;  // a saturated magnetometer reads no field
  calibration::RawSample raw;
  raw.t_s = static_cast<double>(sample.t_ns) * 1e-9;
  raw.accel = sample.accel_mps2;
  raw.mag = sample.mag_uT;
  raw.gyro = sample.gyro_rps;
  raw.has_gyro = true;
  const calibration::Progress& before = status_->progress;
  const calibration::ProcedureState state = before.state;
  const int sequence = before.last_event.sequence, target = before.pose;
  status_->progress = procedure_->feed(raw);
  const calibration::Progress& now = status_->progress;
  last_sample_s_ = raw.t_s;
  if (now.state != state || now.last_event.sequence != sequence || now.pose != target ||
      raw.t_s - last_report_s_ >= kReportPeriod_s)
    due_ = true;
}

void CalibrationRun::publish_due() {
  std::optional<api::ProcedureStatus> report;
  {
    std::lock_guard lock(mutex_);
    if (!due_ || !status_) return;
    due_ = false;
    last_report_s_ = last_sample_s_;
    report = status_;
  }
  publish_(*report);  // outside the lock: the watch's hub takes its own
}

}  // namespace physiod::daemon
