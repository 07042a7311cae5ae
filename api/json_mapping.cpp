// HealthReport -> JSON.
#include "api/json_mapping.h"

namespace physiod::api {

nlohmann::json to_json(const HealthReport& h) {
  nlohmann::json devices = nlohmann::json::array();
  // "checking": the start-up quick_check still runs (daemon/integrity_check.h).
  bool all_ok = h.database.state == "open" && (h.database.integrity == "ok" || h.database.integrity == "checking") &&
                !h.store.disk_full;
  for (const DeviceHealth& d : h.devices) {
    devices.push_back({{"name", d.name}, {"source", d.source}, {"state", d.state}, {"detail", d.detail}});
    if (d.state == "failed") all_ok = false;
  }
  return {
      {"status", all_ok ? "ok" : "degraded"},
      {"version", h.version},
      {"uptime_s", h.uptime_s},
      {"database",
       {{"path", h.database.path},
        {"state", h.database.state},
        {"schema_version", h.database.schema_version},
        {"journal_mode", h.database.journal_mode},
        {"foreign_keys", h.database.foreign_keys},
        {"integrity", h.database.integrity}}},
      {"devices", devices},
      {"faults",
       {{"http_requests", h.faults.http_requests},
        {"http_malformed", h.faults.http_malformed},
        {"http_internal_errors", h.faults.http_internal_errors},
        {"watch_errors", h.faults.watch_errors},
        {"event_loop_exceptions", h.faults.event_loop_exceptions},
        {"device_thread_exceptions", h.faults.device_thread_exceptions}}},
      {"store",
       {{"last_committed_seq", h.store.last_committed_seq},
        {"commits", h.store.commits},
        {"disk_full", h.store.disk_full},
        {"last_error", h.store.last_error},
        {"dropped_imu_chunks", h.store.dropped_imu_chunks},
        {"queued_records", h.store.queued_records},
        {"dropped_imu_batches", h.store.dropped_imu_batches},
        {"late_inputs", h.store.late_inputs}}},
  };
}

}  // namespace physiod::api
