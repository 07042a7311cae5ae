// The bounded hand-over from the device threads to the session pipeline's thread.
// Breaths, device statuses and session controls are never dropped (about one every 3 s, so their lane
// cannot grow while the pipeline runs); IMU batches are dropped, newest first, once
// `imu_capacity` of them wait, and counted: a stalled pipeline then loses raw samples
// (the phase detector treats the hole as a gap) instead of memory without bound.
// Thread-safe.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <stop_token>
#include <vector>

#include "daemon/session/session_input.h"

namespace physiod::daemon::session {

class InputQueue {
 public:
  explicit InputQueue(std::size_t imu_capacity) : imu_capacity_(imu_capacity) {}

  // False when the batch was dropped (the queue held imu_capacity batches).
  bool push(ImuBatch batch);
  void push(BreathInput breath);
  void push(DeviceStatusInput status);
  void push(SessionControl control);

  // Moves everything queued into `out` (appended, in push order) once there is
  // something, or `wait` has passed, or a stop was requested.
  void pop_all(std::vector<SessionInput>& out, std::chrono::milliseconds wait, std::stop_token stop);

  std::uint64_t dropped_imu_batches() const;

 private:
  void push_event(SessionInput e);

  const std::size_t imu_capacity_;
  mutable std::mutex mutex_;  // guards what follows
  std::condition_variable_any ready_;
  std::deque<SessionInput> queue_;
  std::size_t imu_batches_ = 0;  // of queue_
  std::uint64_t dropped_imu_batches_ = 0;
};

}  // namespace physiod::daemon::session
