// The calibration routes on the daemon (see calibration_service.h).
#include "daemon/calibration_service.h"

namespace physiod::daemon {
namespace {

// The driver's samples are in SI units (drivers/imu/imu_sample.h): what the calibrations
// are made on, and what a session can then apply (session/calibration_in_use.h).
constexpr const char* kAccelUnits = "m/s^2";
constexpr const char* kMagUnits = "uT";

std::string session_running(std::int64_t id) {
  return "session " + std::to_string(id) + " is running: calibrate between sessions";
}

}  // namespace

CalibrationService::CalibrationService(db::Database& database, CalibrationRun& run, session::SessionManager& sessions,
                                       std::string software)
    : run_(run), sessions_(sessions), records_(database, std::move(software)) {}

api::ProcedureReply CalibrationService::start(const api::ProcedureRequest& request) {
  if (const std::optional<std::int64_t> live = sessions_.running())
    return {api::Outcome::conflict, session_running(*live), {}};
  const auto reference = api::reference_of(request.reference, api::today_utc_date());
  if (const std::string* error = std::get_if<std::string>(&reference)) return {api::Outcome::unprocessable, *error, {}};
  calibration::GuidedOptions options;
  options.reference = std::get<api::CalibrationReference>(reference).values;
  if (request.hold_s) options.stillness.hold_s = *request.hold_s;
  options.accel_raw_units = kAccelUnits;
  options.mag_raw_units = kMagUnits;
  return run_.start(std::move(options), std::get<api::CalibrationReference>(reference));
}

api::ProcedureReply CalibrationService::command(api::ProcedureCommand command, std::optional<int> pose) {
  if (command != api::ProcedureCommand::finish) return run_.command(command, pose);
  std::optional<api::ProcedureStatus> computed = run_.finish();
  if (!computed) return {api::Outcome::conflict, "no calibration is running: start one (POST /api/v1/calibrations)", {}};
  // A procedure that could not compute (too few poses) stays, so that poses can be taken
  // again; its state says why.
  if (computed->progress.state != calibration::ProcedureState::done) return {api::Outcome::ok, "", computed};
  return {api::Outcome::ok, "", run_.stored(records_.store(computed->progress, computed->reference))};
}

api::CalibrationReply CalibrationService::activate(std::int64_t id) {
  if (const std::optional<std::int64_t> live = sessions_.running())
    return {api::Outcome::conflict, session_running(*live), {}};
  api::CalibrationReply r = records_.activate(id);
  if (r.outcome == api::Outcome::ok) sessions_.apply_active_calibration();
  return r;
}

}  // namespace physiod::daemon
