// The libgpiod v1 data-ready line (see gpiod_line.h). gpiod.h 1.6: gpiod_chip_open_lookup,
// gpiod_chip_get_line, gpiod_line_request_rising_edge_events, gpiod_line_event_get_fd,
// gpiod_line_event_read_multiple (which blocks when nothing is pending, hence the
// poll with a zero timeout before each read).
#include "drivers/gpio/gpiod_line.h"

#include <gpiod.h>
#include <poll.h>

#include <cerrno>
#include <charconv>
#include <cstring>

#include "drivers/device_access.h"

namespace physiod::drivers::gpio {

namespace {

constexpr unsigned int kMaxOffset = 65535;
// Events read per gpiod_line_event_read_multiple (the kernel's v1 FIFO holds 16).
constexpr unsigned int kEventsPerRead = 16;
// A bound on one read_edges() call, so a line toggling faster than we read cannot keep
// the caller draining forever; the rest is read on the next call.
constexpr std::size_t kMaxEdgesPerCall = 1024;
constexpr std::int64_t kNsPerS = 1'000'000'000;

std::string open_hint(int e, const std::string& chip) {
  switch (e) {
    case ENOENT: return " (no chip by that name, path, number or label; gpiodetect lists them)";
    case EACCES:
    case EPERM: return access_hint(chip.find('/') == std::string::npos ? "/dev/" + chip : chip);
    case ENOTTY:
    case ENODEV: return " (not a GPIO character device)";
    default: return "";
  }
}

}  // namespace

GpioLineSpecParsed parse_gpio_line_spec(std::string_view text) {
  const std::string quoted = "gpio line '" + std::string(text) + "'";
  const std::string expected = ": expected CHIP:LINE, e.g. gpiochip0:17 or /dev/gpiochip0:17";
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos) return {{}, quoted + expected};
  const std::string_view chip = text.substr(0, colon);
  const std::string_view offset = text.substr(colon + 1);
  if (chip.empty()) return {{}, quoted + ": no chip before ':'" + expected};
  if (offset.empty()) return {{}, quoted + ": no line number after ':'" + expected};
  unsigned long value = 0;
  const auto [end, ec] = std::from_chars(offset.data(), offset.data() + offset.size(), value);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && end == offset.data() + offset.size() &&
                                              value > kMaxOffset))
    return {{}, quoted + ": line number " + std::string(offset) + " is out of range (0.." +
                    std::to_string(kMaxOffset) + ")"};
  if (ec != std::errc() || end != offset.data() + offset.size())
    return {{}, quoted + ": line number '" + std::string(offset) + "' is not a decimal number" + expected};
  return {{std::string(chip), static_cast<unsigned int>(value)}, {}};
}

GpiodLineOpened open_gpiod_line(std::string_view spec, const std::string& consumer) {
  GpioLineSpecParsed parsed = parse_gpio_line_spec(spec);
  if (!parsed.error.empty()) return {nullptr, parsed.error};
  return open_gpiod_line(parsed.spec, consumer);
}

GpiodLineOpened open_gpiod_line(const GpioLineSpec& spec, const std::string& consumer) {
  const std::string name = spec.chip + ":" + std::to_string(spec.offset);
  gpiod_chip* chip = ::gpiod_chip_open_lookup(spec.chip.c_str());
  if (chip == nullptr) {
    const int e = errno;
    return {nullptr, name + ": cannot open GPIO chip '" + spec.chip + "': " + std::strerror(e) + open_hint(e, spec.chip)};
  }
  gpiod_line* line = ::gpiod_chip_get_line(chip, spec.offset);
  if (line == nullptr) {
    const int e = errno;
    const unsigned int lines = ::gpiod_chip_num_lines(chip);
    ::gpiod_chip_close(chip);
    if (spec.offset >= lines)
      return {nullptr, name + ": " + spec.chip + " has " + std::to_string(lines) + " lines (0.." +
                           std::to_string(lines == 0 ? 0 : lines - 1) + "), no line " + std::to_string(spec.offset)};
    return {nullptr, name + ": cannot get line " + std::to_string(spec.offset) + ": " + std::strerror(e)};
  }
  if (::gpiod_line_request_rising_edge_events(line, consumer.c_str()) < 0) {
    const int e = errno;
    std::string message = name + ": cannot request rising-edge events: " + std::strerror(e);
    if (e == EBUSY) {
      const char* holder = ::gpiod_line_consumer(line);
      message += holder != nullptr ? std::string(" (the line is held by '") + holder + "')" : " (the line is in use)";
    }
    ::gpiod_chip_close(chip);
    return {nullptr, message};
  }
  const int fd = ::gpiod_line_event_get_fd(line);
  if (fd < 0) {
    const int e = errno;
    ::gpiod_chip_close(chip);
    return {nullptr, name + ": no event descriptor: " + std::strerror(e)};
  }
  return {std::unique_ptr<GpiodLine>(new GpiodLine(chip, line, fd, name)), {}};
}

GpiodLine::~GpiodLine() {
  ::gpiod_line_release(line_);
  ::gpiod_chip_close(chip_);
}

EdgeRead GpiodLine::read_edges() {
  EdgeRead r;
  gpiod_line_event events[kEventsPerRead];
  while (r.edges.size() < kMaxEdgesPerCall) {
    pollfd p{fd_, POLLIN, 0};
    const int n = ::poll(&p, 1, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      r.error = name_ + ": poll: " + std::strerror(errno);
      break;
    }
    if (n == 0) break;
    if ((p.revents & POLLIN) == 0) {
      // POLLHUP / POLLERR / POLLNVAL without data: the chip went away (unbound, unplugged).
      r.error = name_ + ": the GPIO line is gone";
      break;
    }
    const int got = ::gpiod_line_event_read_multiple(line_, events, kEventsPerRead);
    if (got < 0) {
      r.error = name_ + ": reading line events: " + std::strerror(errno);
      break;
    }
    for (int i = 0; i < got; ++i) {
      if (events[i].event_type != GPIOD_LINE_EVENT_RISING_EDGE) continue;
      r.edges.push_back(Edge{static_cast<std::int64_t>(events[i].ts.tv_sec) * kNsPerS + events[i].ts.tv_nsec});
    }
    if (got == 0) break;
  }
  return r;
}

}  // namespace physiod::drivers::gpio
