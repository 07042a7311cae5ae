// The shared state of the WebSocket watch (GET /api/v1/watch upgraded; DESIGN.md: one
// JSON object per frame with a "class" member, a "version" frame first, like gpsd's
// watch protocol). Producers on any thread publish() frames; the hub hands each to every
// connected WatchSession (a WatchSubscriber), which queues and writes it on its own connection's executor.
// As in Beast's websocket chat-multi example, publish() copies the sessions' weak
// pointers under the lock and sends outside it, so a slow or closing connection never
// holds up a producer (the IMU and gas threads), and a session that has gone is skipped.
//
// A client that joins late still learns the devices' states: the latest "status" frame
// of each device is kept and sent after the version frame.
//
// Thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace physiod::api {

class WatchSubscriber;

struct WatchCounters {
  std::uint64_t frames_published = 0;
  std::uint64_t clients_joined = 0;
  std::uint64_t frames_dropped = 0;  // frames not queued because a client's queue was full
};

class WatchHub {
 public:
  explicit WatchHub(std::string version_frame) : version_frame_(std::move(version_frame)) {}

  // A frame for every connected client.
  void publish(std::string frame);
  // A device's status frame: published, and kept for clients that join later.
  void publish_status(const std::string& device, std::string frame);

  // Called by a session once its handshake is done: returns what it must send first
  // (the version frame, then the kept status frames), atomically with its joining, so
  // that it misses nothing published in between.
  std::vector<std::shared_ptr<const std::string>> join(const std::shared_ptr<WatchSubscriber>& session);
  void leave(const WatchSubscriber* session);
  void count_dropped() {
    std::lock_guard lock(mutex_);
    ++counters_.frames_dropped;
  }

  std::size_t clients() const;
  WatchCounters counters() const;

 private:
  void send(std::shared_ptr<const std::string> frame);

  const std::string version_frame_;
  mutable std::mutex mutex_;  // guards what follows
  std::map<const WatchSubscriber*, std::weak_ptr<WatchSubscriber>> sessions_;
  std::map<std::string, std::shared_ptr<const std::string>> status_;
  WatchCounters counters_;
};

}  // namespace physiod::api
