// The WebSocket watch's shared state (see watch_hub.h).
#include "api/watch_hub.h"

#include "api/watch_subscriber.h"

namespace physiod::api {

void WatchHub::publish(std::string frame) { send(std::make_shared<const std::string>(std::move(frame))); }

void WatchHub::publish_status(const std::string& device, std::string frame) {
  auto shared = std::make_shared<const std::string>(std::move(frame));
  {
    std::lock_guard lock(mutex_);
    status_[device] = shared;
  }
  send(std::move(shared));
}

void WatchHub::send(std::shared_ptr<const std::string> frame) {
  std::vector<std::weak_ptr<WatchSubscriber>> targets;
  {
    std::lock_guard lock(mutex_);
    ++counters_.frames_published;
    targets.reserve(sessions_.size());
    for (const auto& [key, session] : sessions_) targets.push_back(session);
  }
  for (const std::weak_ptr<WatchSubscriber>& w : targets)
    if (const std::shared_ptr<WatchSubscriber> s = w.lock()) s->send(frame);
}

std::vector<std::shared_ptr<const std::string>> WatchHub::join(const std::shared_ptr<WatchSubscriber>& session) {
  std::lock_guard lock(mutex_);
  sessions_[session.get()] = session;
  ++counters_.clients_joined;
  std::vector<std::shared_ptr<const std::string>> first{std::make_shared<const std::string>(version_frame_)};
  for (const auto& [device, frame] : status_) first.push_back(frame);
  return first;
}

void WatchHub::leave(const WatchSubscriber* session) {
  std::lock_guard lock(mutex_);
  sessions_.erase(session);
}

std::size_t WatchHub::clients() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

WatchCounters WatchHub::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

}  // namespace physiod::api
