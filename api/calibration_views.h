// What the API says of calibrations: a stored one, and where the guided procedure stands.
// Made by the daemon (daemon/calibration_run.h, daemon/records/calibration_records.h),
// written by api/calibration_procedure_json.h, on REST and on the watch.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "api/calibration_json.h"
#include "model/calibration/guided_procedure.h"

namespace physiod::api {

// A stored calibration (GET /api/v1/calibrations[/{id}]): its JSON as stored (that of
// api/calibration_json.h, as `physio calibrate` writes it) and whether it is its sensor's
// active one, which the next session applies.
struct CalibrationView {
  std::int64_t id = 0;
  std::string created_utc;
  bool active = false;
  std::string json;
};

// Where the procedure stands (also the watch's "calibration" frames): running (the
// procedure's own state in progress), cancelled, or stored (finish: the calibrations it
// stored, accelerometer then magnetometer).
enum class ProcedureRun { running, cancelled, stored };
struct ProcedureStatus {
  ProcedureRun run = ProcedureRun::running;
  calibration::Progress progress;
  CalibrationReference reference;  // what the procedure is judged against
  std::vector<CalibrationView> stored;
};

}  // namespace physiod::api
