// The pipeline's input queue (see input_queue.h).
#include "daemon/session/input_queue.h"

#include <utility>

namespace physiod::daemon::session {

bool InputQueue::push(ImuBatch batch) {
  {
    std::lock_guard lock(mutex_);
    if (imu_batches_ >= imu_capacity_) {
      ++dropped_imu_batches_;
      return false;
    }
    ++imu_batches_;
    queue_.emplace_back(std::move(batch));
  }
  ready_.notify_one();
  return true;
}

void InputQueue::push(BreathInput breath) { push_event(std::move(breath)); }
void InputQueue::push(DeviceStatusInput status) { push_event(std::move(status)); }
void InputQueue::push(SessionControl control) { push_event(std::move(control)); }

void InputQueue::push_event(SessionInput e) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(e));
  }
  ready_.notify_one();
}

void InputQueue::pop_all(std::vector<SessionInput>& out, std::chrono::milliseconds wait, std::stop_token stop) {
  std::unique_lock lock(mutex_);
  ready_.wait_for(lock, stop, wait, [this] { return !queue_.empty(); });
  for (SessionInput& e : queue_) out.push_back(std::move(e));
  queue_.clear();
  imu_batches_ = 0;
}

std::uint64_t InputQueue::dropped_imu_batches() const {
  std::lock_guard lock(mutex_);
  return dropped_imu_batches_;
}

}  // namespace physiod::daemon::session
