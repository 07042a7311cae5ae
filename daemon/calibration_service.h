// The calibration routes on the daemon (api/backend.h's calibration calls): the guided
// procedure on the live IMU (calibration_run.h) between sessions, the stored calibrations
// (records/calibration_records.h), and the active one told to the pipeline when it changes
// (session_manager.h apply_active_calibration). On the server's backend thread, as every
// backend call: a session's start and a calibration's start cannot cross.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "api/backend.h"
#include "daemon/calibration_run.h"
#include "daemon/records/calibration_records.h"
#include "daemon/session/session_manager.h"
#include "db/database.h"

namespace physiod::daemon {

class CalibrationService {
 public:
  CalibrationService(db::Database& database, CalibrationRun& run, session::SessionManager& sessions,
                     std::string software);

  api::ProcedureReply start(const api::ProcedureRequest& request);
  api::ProcedureReply procedure() const { return run_.status(); }
  // finish stores what the procedure computed (both sensors, not active) and ends it.
  api::ProcedureReply command(api::ProcedureCommand command, std::optional<int> pose);
  bool running() const { return run_.running(); }

  std::vector<api::CalibrationView> list() const { return records_.list(); }
  api::CalibrationReply get(std::int64_t id) const { return records_.get(id); }
  api::CalibrationReply import(const std::string& json) { return records_.import(json); }
  // Refused during a session (its calibration is fixed for it).
  api::CalibrationReply activate(std::int64_t id);

 private:
  CalibrationRun& run_;
  session::SessionManager& sessions_;
  records::CalibrationRecords records_;
};

}  // namespace physiod::daemon
