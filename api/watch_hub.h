// The shared state of the WebSocket watch (GET /api/v1/watch upgraded; DESIGN.md: one
// JSON object per frame with a "class" member, a "version" frame first, like gpsd's
// watch protocol). Producers on any thread publish() frames; the hub hands each to every
// connected WatchSession (a WatchSubscriber), which queues and writes it on its own connection's executor.
// As in Beast's websocket chat-multi example, publish() copies the sessions' weak
// pointers under the lock and sends outside it, so a slow or closing connection never
// holds up a producer (the IMU and gas threads), and a session that has gone is skipped.
//
// A client that joins late learns at once where things stand: the hub keeps the latest
// frame under each key a producer names (publish_kept: a device's "status", the current
// session, phase, zone, last cue, last breath, the latest model of each output) and sends
// them after the version frame, in the order the keys first came. The session's kept
// frames are forgotten when the next session starts; the devices' are the daemon's.
//
// Thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "api/watch_frame.h"

namespace physiod::api {

class WatchSubscriber;

struct WatchCounters {
  std::uint64_t frames_published = 0;
  std::uint64_t clients_joined = 0;
  std::uint64_t frames_dropped = 0;  // frames not queued because a client's queue was full
};

// How long a kept frame stays current: the daemon's life, or the session's.
enum class KeptFor { daemon, session };

class WatchHub {
 public:
  explicit WatchHub(std::string version_frame)
      : version_frame_(make_frame(WatchClass::version, std::move(version_frame))) {}

  // A frame for every connected client.
  void publish(WatchClass cls, std::string text);
  // Published, and kept under `key` for clients that join later (replacing the last one).
  void publish_kept(KeptFor scope, const std::string& key, WatchClass cls, std::string text);
  // A new session: the last session's kept frames no longer say where things stand.
  void forget(KeptFor scope);

  // Called by a session once its handshake is done: returns what it must send first
  // (the version frame, then the kept frames), atomically with its joining, so
  // that it misses nothing published in between.
  std::vector<SharedFrame> join(const std::shared_ptr<WatchSubscriber>& session);
  void leave(const WatchSubscriber* session);
  void count_dropped() {
    std::lock_guard lock(mutex_);
    ++counters_.frames_dropped;
  }

  std::size_t clients() const;
  WatchCounters counters() const;

 private:
  void send(SharedFrame frame);

  struct Kept {
    KeptFor scope;
    std::string key;
    SharedFrame frame;
  };

  const SharedFrame version_frame_;
  mutable std::mutex mutex_;  // guards what follows
  std::map<const WatchSubscriber*, std::weak_ptr<WatchSubscriber>> sessions_;
  std::vector<Kept> kept_;  // in the order their keys first came; a handful
  WatchCounters counters_;
};

}  // namespace physiod::api
