// The interface api/ needs from the rest of physiod. The daemon implements it;
// tests implement it with fixed values. Calls come from the server's thread.
#pragma once

#include <string>
#include <vector>

#include "api/fault_counters.h"

namespace physiod::api {

struct DatabaseHealth {
  std::string path;
  std::string state;          // "open", "error"
  int schema_version = 0;
  std::string journal_mode;
  bool foreign_keys = false;
  std::string integrity;      // "ok" or SQLite's first complaint
};

struct DeviceHealth {
  std::string name;           // "imu", "gas"
  std::string source;         // "simulated", "hardware"
  std::string state;          // drivers::DeviceState name
  std::string detail;
};

struct HealthReport {
  std::string version;
  double uptime_s = 0.0;
  DatabaseHealth database;
  std::vector<DeviceHealth> devices;
  FaultReport faults;         // what the boundaries caught (fault_counters.h)
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual HealthReport health() const = 0;
};

}  // namespace physiod::api
