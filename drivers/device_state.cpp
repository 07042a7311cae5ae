// Names of device states, as they appear in health JSON.
#include "drivers/device_state.h"

namespace physiod::drivers {

std::string_view to_string(DeviceState s) {
  switch (s) {
    case DeviceState::not_started: return "not_started";
    case DeviceState::connecting: return "connecting";
    case DeviceState::streaming: return "streaming";
    case DeviceState::reconnecting: return "reconnecting";
    case DeviceState::failed: return "failed";
  }
  return "unknown";
}

std::string_view to_string(DeviceSource s) {
  return s == DeviceSource::hardware ? "hardware" : "simulated";
}

}  // namespace physiod::drivers
