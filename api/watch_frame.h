// One frame of the WebSocket watch (DESIGN.md "WebSocket frames"): its JSON text and its
// class, so that a connection can pass or skip it by the client's selection
// (watch_selection.h) without parsing it again. Made once by a producer and shared,
// read-only, by every connection that sends it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace physiod::api {

// The frame classes. The first kSelectableClasses a client may switch off with a "watch"
// message; the others answer the client or describe the connection and always go.
enum class WatchClass : std::uint8_t {
  imu,
  stride,
  phase,
  breath,
  cue,
  zone,
  model,
  session,
  marker,
  calibration,
  status,
  version,  // from here on: always sent
  error,
  pong,
  watch,
};
inline constexpr std::size_t kSelectableClasses = static_cast<std::size_t>(WatchClass::version);
inline constexpr std::size_t kWatchClasses = static_cast<std::size_t>(WatchClass::watch) + 1;

// The "class" member's spelling; watch_class_of() is its inverse (nullopt: not a class).
std::string_view to_string(WatchClass c);
std::optional<WatchClass> watch_class_of(std::string_view name);
constexpr bool selectable(WatchClass c) { return static_cast<std::size_t>(c) < kSelectableClasses; }

struct WatchFrame {
  WatchClass cls;
  std::string text;  // one JSON object whose "class" is to_string(cls)
};
using SharedFrame = std::shared_ptr<const WatchFrame>;

inline SharedFrame make_frame(WatchClass cls, std::string text) {
  return std::make_shared<const WatchFrame>(WatchFrame{cls, std::move(text)});
}

}  // namespace physiod::api
