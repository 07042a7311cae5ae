// A virtual data-ready line for tests and the simulator: a producer (a device model, a
// test) raise()s an edge with its timestamp; the consumer polls fd() (an eventfd,
// eventfd(2)) and drains the edges with read_edges(). The queue is bounded like the
// kernel's line-event FIFO (gpiolib-cdev: 16 events per line in the v1 uAPI): when it is
// full the new edge is dropped, as the kernel drops it, and counted in `missed`, so a
// slow consumer sees here what it would see on the gateway.
//
// Thread-safe: raise() may be called from a producer thread while another thread polls
// and reads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "drivers/gpio/data_ready_line.h"

namespace physiod::drivers::gpio {

struct VirtualLineOptions {
  std::size_t capacity = 16;  // edges queued before new ones are dropped (>= 1)
};

class VirtualLine;
struct VirtualLineOpened {
  std::unique_ptr<VirtualLine> line;  // empty when the eventfd could not be made
  std::string message;
};
VirtualLineOpened make_virtual_line(const VirtualLineOptions& options = {});

class VirtualLine final : public DataReadyLine {
 public:
  ~VirtualLine() override;
  VirtualLine(const VirtualLine&) = delete;
  VirtualLine& operator=(const VirtualLine&) = delete;

  // Queues an edge at `timestamp_ns` (CLOCK_MONOTONIC, like a real line's) and makes
  // fd() readable; dropped and counted when the queue is full.
  void raise(std::int64_t timestamp_ns);

  int fd() const override { return fd_; }
  EdgeRead read_edges() override;  // everything queued, oldest first, and the drops since the last read
  std::string_view name() const override { return "virtual"; }

 private:
  friend VirtualLineOpened make_virtual_line(const VirtualLineOptions& options);
  VirtualLine(int fd, std::size_t capacity) : fd_(fd), capacity_(capacity) {}

  const int fd_;
  const std::size_t capacity_;
  std::mutex mutex_;                 // guards the queue, the count and the eventfd's counter
  std::deque<Edge> queue_;
  std::uint64_t missed_ = 0;
};

}  // namespace physiod::drivers::gpio
