// The virtual data-ready line (see virtual_line.h). The eventfd's counter is non-zero
// exactly when the queue holds an edge or a drop is unreported: raise() and read_edges()
// change both under one lock, so poll() never reports readable with nothing to read,
// and never misses an edge.
#include "drivers/gpio/virtual_line.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace physiod::drivers::gpio {

VirtualLineOpened make_virtual_line(const VirtualLineOptions& options) {
  if (options.capacity < 1) return {nullptr, "virtual line: capacity must be at least 1"};
  const int fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (fd < 0) return {nullptr, std::string("virtual line: eventfd: ") + std::strerror(errno)};
  return {std::unique_ptr<VirtualLine>(new VirtualLine(fd, options.capacity)), {}};
}

VirtualLine::~VirtualLine() { ::close(fd_); }

void VirtualLine::raise(std::int64_t timestamp_ns) {
  const std::lock_guard lock(mutex_);
  const bool was_signalled = !queue_.empty() || missed_ > 0;
  if (queue_.size() < capacity_) {
    queue_.push_back(Edge{timestamp_ns});
  } else {
    ++missed_;
  }
  if (!was_signalled) {
    const std::uint64_t one = 1;
    // Cannot fail: the counter is 0 here and the eventfd is ours (EAGAIN only at 2^64-2).
    [[maybe_unused]] const ssize_t n = ::write(fd_, &one, sizeof one);
  }
}

EdgeRead VirtualLine::read_edges() {
  const std::lock_guard lock(mutex_);
  EdgeRead r;
  std::uint64_t counter = 0;
  // Resets the counter to 0 (EAGAIN when it already was: nothing pending).
  if (::read(fd_, &counter, sizeof counter) < 0 && errno != EAGAIN)
    r.error = std::string("virtual line: read: ") + std::strerror(errno);
  r.edges.assign(queue_.begin(), queue_.end());
  r.missed = missed_;
  queue_.clear();
  missed_ = 0;
  return r;
}

}  // namespace physiod::drivers::gpio
