// What the watch hub (watch_hub.h) sees of a connected client: something that queues a
// frame. WatchSession implements it for a plain and for a TLS connection alike.
#pragma once

#include <memory>
#include <string>

namespace physiod::api {

class WatchSubscriber {
 public:
  virtual ~WatchSubscriber() = default;
  // Thread-safe: queues `frame` on the client's own executor.
  virtual void send(std::shared_ptr<const std::string> frame) = 0;
};

}  // namespace physiod::api
