// The daemon's implementation of api::Backend: answers the API from the live state.
#pragma once

#include <chrono>
#include <vector>

#include "api/backend.h"
#include "db/database.h"
#include "drivers/device_state.h"

namespace physiod::daemon {

class DaemonBackend final : public api::Backend {
 public:
  DaemonBackend(const db::Database& database, std::vector<drivers::DeviceStatus> devices);
  api::HealthReport health() const override;

 private:
  const db::Database& database_;
  std::vector<drivers::DeviceStatus> devices_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace physiod::daemon
