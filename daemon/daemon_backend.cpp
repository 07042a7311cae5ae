// Health from the database report and the device states.
#include "daemon/daemon_backend.h"

#include "physiod_version.h"

namespace physiod::daemon {

DaemonBackend::DaemonBackend(db::Database& database, IntegrityResult integrity, DeviceStates devices,
                             const api::FaultCounters& faults, session::SessionManager& sessions, StoreState store,
                             CalibrationService& calibration, SimulatedImu simulated_imu,
                             const records::ModelRefits& refits)
    : database_(database),
      integrity_(std::move(integrity)),
      devices_(std::move(devices)),
      faults_(faults),
      sessions_(sessions),
      store_(std::move(store)),
      calibration_(calibration),
      simulated_imu_(std::move(simulated_imu)),
      refits_(refits),
      athletes_(database, [&sessions](std::int64_t id) { return sessions.view(id).session; }) {}

api::SessionReply DaemonBackend::start_session(const api::SessionStart& r) {
  if (calibration_.running())
    return {api::Outcome::conflict, "a calibration is running: finish or cancel it before a session", {}};
  return guarded([&] { return sessions_.start(r); });
}

api::SimulationReply DaemonBackend::hold_simulated_imu(const std::optional<api::SimulatedPose>& pose) {
  if (!simulated_imu_) return {api::Outcome::not_found, "the IMU is not simulated (physiod --simulate)"};
  simulated_imu_(pose);
  return {api::Outcome::ok, pose ? "the simulated IMU is held still in the pose" : "the simulated IMU is on the ankle"};
}


api::HealthReport DaemonBackend::health() const {
  api::HealthReport h;
  h.version = kVersion;
  h.uptime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  const db::OpenReport& r = database_.report();
  h.database = {database_.path().string(), "open", r.schema_version, r.journal_mode, r.foreign_keys, integrity_()};
  for (const drivers::DeviceStatus& d : devices_()) {
    h.devices.push_back({d.name, std::string(to_string(d.source)), std::string(to_string(d.state)), d.detail});
  }
  h.faults = api::snapshot(faults_);
  h.store = store_();
  return h;
}

}  // namespace physiod::daemon
