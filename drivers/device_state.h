// The life-cycle state every device driver reports (health endpoint, dashboard).
#pragma once

#include <string>
#include <string_view>

namespace physiod::drivers {

enum class DeviceState {
  not_started,   // configured, not opened yet
  connecting,    // opening / probing / configuring
  streaming,     // delivering samples
  reconnecting,  // lost, retrying with backoff
  failed,        // gave up; detail says why
};

std::string_view to_string(DeviceState s);

// Where a device's data comes from.
enum class DeviceSource { hardware, simulated };

std::string_view to_string(DeviceSource s);

struct DeviceStatus {
  std::string name;          // "imu", "gas"
  DeviceSource source = DeviceSource::simulated;
  DeviceState state = DeviceState::not_started;
  std::string detail;        // last error or a human note, may be empty
};

}  // namespace physiod::drivers
