// What the watch hub (watch_hub.h) sees of a connected client: something that queues a
// frame. WatchSession implements it for a plain and for a TLS connection alike.
#pragma once

#include "api/watch_frame.h"

namespace physiod::api {

class WatchSubscriber {
 public:
  virtual ~WatchSubscriber() = default;
  // Thread-safe: queues `frame` on the client's own executor (unless the client's
  // selection skips its class).
  virtual void send(SharedFrame frame) = 0;
};

}  // namespace physiod::api
