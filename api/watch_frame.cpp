// The watch's frame classes (see watch_frame.h).
#include "api/watch_frame.h"

#include <array>

namespace physiod::api {
namespace {

constexpr std::array<std::string_view, kWatchClasses> kNames = {
    "imu", "stride", "phase", "breath", "cue", "zone", "model", "session",
    "marker", "calibration", "status", "version", "error", "pong", "watch"};

}  // namespace

std::string_view to_string(WatchClass c) { return kNames[static_cast<std::size_t>(c)]; }

std::optional<WatchClass> watch_class_of(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == name) return static_cast<WatchClass>(i);
  return std::nullopt;
}

}  // namespace physiod::api
