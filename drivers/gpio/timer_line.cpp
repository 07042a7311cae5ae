// The timer data-ready line (see timer_line.h). timerfd_create(2): read() gives the
// number of expirations since the last read as a uint64, EAGAIN when there were none
// (TFD_NONBLOCK); an absolute (TFD_TIMER_ABSTIME) first expiry with an interval keeps
// every expiry on t0 + n * period, however late the reads.
#include "drivers/gpio/timer_line.h"

#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

namespace physiod::drivers::gpio {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr double kMaxRateHz = 1e6;  // a 1 us period: far above any IMU data rate

timespec to_timespec(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(t_ns % kNsPerS);
  return ts;
}

}  // namespace

TimerLineOpened make_timer_line(const TimerLineOptions& options) {
  if (!(options.rate_hz > 0) || !(options.rate_hz <= kMaxRateHz)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "timer line: rate %g Hz is outside (0, %g] Hz", options.rate_hz, kMaxRateHz);
    return {nullptr, buf};
  }
  if (options.max_edges_per_read < 1) return {nullptr, "timer line: max_edges_per_read must be at least 1"};
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / options.rate_hz));

  const int fd = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  if (fd < 0) return {nullptr, std::string("timer line: timerfd_create: ") + std::strerror(errno)};
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  const std::int64_t origin_ns = static_cast<std::int64_t>(now.tv_sec) * kNsPerS + now.tv_nsec;
  itimerspec spec{};
  spec.it_value = to_timespec(origin_ns + period_ns);
  spec.it_interval = to_timespec(period_ns);
  if (::timerfd_settime(fd, TFD_TIMER_ABSTIME, &spec, nullptr) < 0) {
    const int e = errno;
    ::close(fd);
    return {nullptr, std::string("timer line: timerfd_settime: ") + std::strerror(e)};
  }
  char name[48];
  std::snprintf(name, sizeof name, "timer %g Hz", options.rate_hz);
  return {std::unique_ptr<TimerLine>(new TimerLine(fd, period_ns, origin_ns, options.max_edges_per_read, name)), {}};
}

TimerLine::~TimerLine() { ::close(fd_); }

EdgeRead TimerLine::read_edges() {
  EdgeRead r;
  std::uint64_t k = 0;
  while (::read(fd_, &k, sizeof k) < 0) {
    if (errno == EINTR) continue;
    if (errno != EAGAIN) r.error = std::string("timer line: read: ") + std::strerror(errno);
    return r;
  }
  expirations_ += k;
  const std::uint64_t returned = k < cap_ ? k : cap_;
  r.missed = k - returned;
  r.edges.reserve(returned);
  // The newest `returned` of the k expirations, oldest first: indices expirations_ - returned + 1 .. expirations_.
  for (std::uint64_t i = expirations_ - returned + 1; i <= expirations_; ++i)
    r.edges.push_back(Edge{origin_ns_ + static_cast<std::int64_t>(i) * period_ns_});
  return r;
}

}  // namespace physiod::drivers::gpio
