// Stored calibrations as the REST API sees them (GET /api/v1/calibrations[/{id}], POST
// .../import, POST .../{id}/activate) and the guided procedure's results stored, over the
// daemon's own connection, on the server's backend thread. A calibration is stored as the
// JSON of api/calibration_json.h (what `physio calibrate` writes) and is used only once it
// is made active (db/session_store.h active_calibration): the next session applies the
// active one of each sensor, and the watch's IMU frames between sessions show it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "api/backend.h"
#include "daemon/session/calibration_in_use.h"
#include "db/database.h"

namespace physiod::daemon::records {

// The active calibration of each sensor, as a session takes it (with the warnings of a
// sensor left uncalibrated).
session::CalibrationChoice choose_active_calibration(const db::Database& database);

class CalibrationRecords {
 public:
  CalibrationRecords(db::Database& database, std::string software);

  std::vector<api::CalibrationView> list() const;
  api::CalibrationReply get(std::int64_t id) const;
  // A calibration made offline: stored (created) when it reads as one (unprocessable with
  // why not); not active.
  api::CalibrationReply import(const std::string& json);
  // Its sensor's active one from now (ok), unless the samples cannot take it
  // (unprocessable: made on another unit, failed its acceptance) or there is none.
  api::CalibrationReply activate(std::int64_t id);
  // The procedure's two results (done), stored, not active: accelerometer, magnetometer.
  std::vector<api::CalibrationView> store(const calibration::Progress& done, const api::CalibrationReference& reference);
  // The active calibrations, as the samples take them (identity for a sensor without one).
  session::CalibrationInUse active() const;

 private:
  db::Database& database_;
  const std::string software_;
};

}  // namespace physiod::daemon::records
