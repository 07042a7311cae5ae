// The WebSocket watch's shared state (see watch_hub.h).
#include "api/watch_hub.h"

#include <algorithm>

#include "api/watch_subscriber.h"

namespace physiod::api {

void WatchHub::publish(WatchClass cls, std::string text) { send(make_frame(cls, std::move(text))); }

void WatchHub::publish_kept(KeptFor scope, const std::string& key, WatchClass cls, std::string text) {
  SharedFrame frame = make_frame(cls, std::move(text));
  {
    std::lock_guard lock(mutex_);
    const auto same = std::find_if(kept_.begin(), kept_.end(), [&](const Kept& k) { return k.key == key; });
    if (same == kept_.end())
      kept_.push_back({scope, key, frame});
    else
      *same = {scope, key, frame};
  }
  send(std::move(frame));
}

void WatchHub::forget(KeptFor scope) {
  std::lock_guard lock(mutex_);
  std::erase_if(kept_, [&](const Kept& k) { return k.scope == scope; });
}

void WatchHub::send(SharedFrame frame) {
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

std::vector<SharedFrame> WatchHub::join(const std::shared_ptr<WatchSubscriber>& session) {
  std::lock_guard lock(mutex_);
  sessions_[session.get()] = session;
  ++counters_.clients_joined;
  std::vector<SharedFrame> first{version_frame_};
  for (const Kept& k : kept_) first.push_back(k.frame);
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
