// The daemon's implementation of api::Backend: answers the API from the live state.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "api/backend.h"
#include "daemon/calibration_service.h"
#include "daemon/records/athlete_records.h"
#include "daemon/records/imu_export.h"
#include "daemon/records/model_refits.h"
#include "daemon/records/session_exports.h"
#include "daemon/session/session_manager.h"
#include "db/database.h"
#include "drivers/device_state.h"

namespace physiod::daemon {

class DaemonBackend final : public api::Backend {
 public:
  // `devices` is asked for the device states on every health request (from the server's
  // thread; it must be thread-safe).
  using DeviceStates = std::function<std::vector<drivers::DeviceStatus>()>;
  // `integrity` gives the start-up check's result (daemon/integrity_check.h), asked the same way.
  using IntegrityResult = std::function<std::string()>;
  // The store's state, asked the same way.
  using StoreState = std::function<api::StoreHealth()>;
  // physiod --simulate's hold of the simulated IMU (none: the IMU is real).
  using SimulatedImu = std::function<void(const std::optional<api::SimulatedPose>&)>;
  DaemonBackend(db::Database& database, IntegrityResult integrity, DeviceStates devices,
                const api::FaultCounters& faults, session::SessionManager& sessions, StoreState store,
                CalibrationService& calibration, SimulatedImu simulated_imu, const records::ModelRefits& refits);
  api::HealthReport health() const override;
  // Refused while a calibration runs: the IMU is in the coach's hand, not on the ankle.
  api::SessionReply start_session(const api::SessionStart& r) override;
  api::SessionReply stop_session(std::int64_t id) override { return guarded([&] { return sessions_.stop(id); }); }
  api::SessionReply session(std::int64_t id) const override { return guarded([&] { return sessions_.view(id); }); }
  api::SessionPage sessions(const api::SessionQuery& q) const override {
    return guarded([&] { return sessions_.list(q); });
  }
  api::SessionReply delete_session(std::int64_t id) override { return guarded([&] { return sessions_.remove(id); }); }
  api::MarkerReply add_marker(std::int64_t id, const api::MarkerRequest& r) override {
    return guarded([&] { return sessions_.mark(id, r); });
  }
  api::ExportReply export_session(std::int64_t id, api::SessionExport what) const override {
    return guarded([&] { return records::export_session(database_, id, what); });
  }
  api::StreamedExport export_imu(std::int64_t id, api::ImuFormat format) const override {
    return guarded([&] { return records::export_imu(database_, id, format); });
  }

  std::vector<api::AthleteView> athletes() const override { return guarded([&] { return athletes_.list(); }); }
  api::AthleteReply create_athlete(const api::AthleteFields& f) override {
    return guarded([&] { return athletes_.create(f); });
  }
  api::AthleteReply athlete(std::int64_t id) const override { return guarded([&] { return athletes_.get(id); }); }
  api::AthleteReply update_athlete(std::int64_t id, const api::AthleteFields& f) override {
    return guarded([&] { return athletes_.update(id, f); });
  }
  api::AthleteReply delete_athlete(std::int64_t id, bool cascade) override {
    return guarded([&] { return athletes_.remove(id, cascade); });
  }
  api::ExportReply export_athlete(std::int64_t id) const override {
    return guarded([&] { return athletes_.export_all(id); });
  }

  api::ProcedureReply start_calibration(const api::ProcedureRequest& r) override {
    return guarded([&] { return calibration_.start(r); });
  }
  api::ProcedureReply calibration_procedure() const override { return calibration_.procedure(); }
  api::ProcedureReply command_calibration(api::ProcedureCommand c, std::optional<int> pose) override {
    return guarded([&] { return calibration_.command(c, pose); });
  }
  std::vector<api::CalibrationView> calibrations() const override { return guarded([&] { return calibration_.list(); }); }
  api::CalibrationReply calibration(std::int64_t id) const override { return guarded([&] { return calibration_.get(id); }); }
  api::CalibrationReply activate_calibration(std::int64_t id) override {
    return guarded([&] { return calibration_.activate(id); });
  }
  api::CalibrationReply import_calibration(const std::string& json) override {
    return guarded([&] { return calibration_.import(json); });
  }
  api::SimulationReply hold_simulated_imu(const std::optional<api::SimulatedPose>& pose) override;
  api::ExportReply refit_model(std::int64_t id, const api::RefitRequest& r) const override {
    return refits_.refit(id, r);
  }

 private:
  // A store that cannot answer now (db::is_unavailable: locked, I/O, full) is the API's
  // 503 (api::Unavailable); any other error goes on as it is (a bug: 500).
  template <class F>
  static auto guarded(F&& f) -> decltype(f()) {
    try {
      return f();
    } catch (const db::DbError& e) {
      if (db::is_unavailable(e)) throw api::Unavailable(std::string("the database cannot answer now: ") + e.what());
      throw;
    }
  }

  db::Database& database_;
  IntegrityResult integrity_;
  DeviceStates devices_;
  const api::FaultCounters& faults_;
  session::SessionManager& sessions_;
  StoreState store_;
  CalibrationService& calibration_;
  SimulatedImu simulated_imu_;
  const records::ModelRefits& refits_;
  records::AthleteRecords athletes_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace physiod::daemon
