// The data-ready line backends (data_ready_line.h): the gpiod line's "CHIP:LINE" parsing
// and its open errors (this machine has no GPIO chip, and gpio-sim / gpio-mockup cannot
// be loaded here, so events on a real line are not exercised); the timer line's period
// grid (loose timing bounds: the machine is noisy, what is asserted is the grid and that
// no edge is lost, not the scheduler); the virtual line's poll()/drain contract.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/stat.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "drivers/gpio/data_ready_line.h"
#include "drivers/gpio/gpiod_line.h"
#include "drivers/gpio/timer_line.h"
#include "drivers/gpio/virtual_line.h"

namespace physiod::drivers::gpio {
namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool readable(int fd, int timeout_ms = 0) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, timeout_ms) == 1 && (p.revents & POLLIN) != 0;
}

// ---- gpiod: spec parsing and open errors ------------------------------------------------

TEST(GpioLineSpec, ParsesChipAndOffset) {
  const struct {
    const char* text;
    const char* chip;
    unsigned int offset;
  } cases[] = {
      {"gpiochip0:17", "gpiochip0", 17},
      {"/dev/gpiochip0:17", "/dev/gpiochip0", 17},
      {"0:4", "0", 4},
      {"pinctrl-bcm2711:0", "pinctrl-bcm2711", 0},
      {"odd:label:5", "odd:label", 5},  // the last ':' splits
      {"gpiochip4:65535", "gpiochip4", 65535},
  };
  for (const auto& c : cases) {
    const GpioLineSpecParsed p = parse_gpio_line_spec(c.text);
    EXPECT_EQ(p.error, "") << c.text;
    EXPECT_EQ(p.spec.chip, c.chip) << c.text;
    EXPECT_EQ(p.spec.offset, c.offset) << c.text;
  }
}

TEST(GpioLineSpec, RejectsMalformedWithOneClearMessage) {
  const struct {
    const char* text;
    const char* says;
  } cases[] = {
      {"", "expected CHIP:LINE"},
      {"gpiochip0", "expected CHIP:LINE"},
      {"gpiochip0:", "no line number"},
      {":17", "no chip"},
      {"gpiochip0:x", "not a decimal number"},
      {"gpiochip0:-1", "not a decimal number"},
      {"gpiochip0:+1", "not a decimal number"},
      {"gpiochip0:17a", "not a decimal number"},
      {"gpiochip0: 17", "not a decimal number"},
      {"gpiochip0:65536", "out of range"},
      {"gpiochip0:99999999999999999999999", "out of range"},
  };
  for (const auto& c : cases) {
    const GpioLineSpecParsed p = parse_gpio_line_spec(c.text);
    EXPECT_NE(p.error.find(c.says), std::string::npos) << "'" << c.text << "' gave: " << p.error;
    EXPECT_NE(p.error.find(std::string("'") + c.text + "'"), std::string::npos) << p.error;
  }
}

TEST(GpiodLine, ParseErrorIsReportedBeforeAnyOpen) {
  const GpiodLineOpened opened = open_gpiod_line("gpiochip0");
  EXPECT_FALSE(opened.line);
  EXPECT_EQ(opened.message, "gpio line 'gpiochip0': expected CHIP:LINE, e.g. gpiochip0:17 or /dev/gpiochip0:17");
}

TEST(GpiodLine, MissingChipNamesChipLineAndError) {
  struct stat st {};
  if (::stat("/dev/gpiochip99", &st) == 0) GTEST_SKIP() << "/dev/gpiochip99 exists here";
  const GpiodLineOpened opened = open_gpiod_line("gpiochip99:17");
  std::printf("  %s\n", opened.message.c_str());
  EXPECT_FALSE(opened.line);
  EXPECT_EQ(opened.message.rfind("gpiochip99:17: cannot open GPIO chip 'gpiochip99': No such file or directory", 0), 0u)
      << opened.message;
}

TEST(GpiodLine, NonChipPathIsRefused) {
  const GpiodLineOpened opened = open_gpiod_line("/dev/null:3");
  std::printf("  %s\n", opened.message.c_str());
  EXPECT_FALSE(opened.line);
  EXPECT_EQ(opened.message.rfind("/dev/null:3: cannot open GPIO chip '/dev/null': ", 0), 0u) << opened.message;
}

// ---- timer line ----------------------------------------------------------------------

TEST(TimerLine, RefusesRatesOutsideTheRange) {
  for (const double rate : {0.0, -10.0, std::nan(""), HUGE_VAL, 2e6}) {
    const TimerLineOpened opened = make_timer_line({.rate_hz = rate});
    EXPECT_FALSE(opened.line) << rate;
    EXPECT_NE(opened.message.find("rate"), std::string::npos) << opened.message;
  }
  EXPECT_FALSE(make_timer_line({.rate_hz = 100, .max_edges_per_read = 0}).line);
}

TEST(TimerLine, PeriodIsTheRoundedReciprocalOfTheRate) {
  // 1125 Hz: the ICM-20948's gyro base rate (ODR = 1.125 kHz / (1 + GYRO_SMPLRT_DIV),
  // DS-000189 section 10); 1e9 / 1125 = 888888.9 ns.
  const TimerLineOpened a = make_timer_line({.rate_hz = 1125});
  ASSERT_TRUE(a.line) << a.message;
  EXPECT_EQ(a.line->period_ns(), 888889);
  EXPECT_EQ(a.line->name(), "timer 1125 Hz");
  const TimerLineOpened b = make_timer_line({.rate_hz = 200});
  ASSERT_TRUE(b.line) << b.message;
  EXPECT_EQ(b.line->period_ns(), 5'000'000);
  const TimerLineOpened c = make_timer_line({.rate_hz = 1125.0 / 11});  // divider 10: 102.27 Hz
  ASSERT_TRUE(c.line) << c.message;
  EXPECT_EQ(c.line->period_ns(), 9'777'778);
}

TEST(TimerLine, NothingPendingBeforeTheFirstPeriod) {
  const TimerLineOpened opened = make_timer_line({.rate_hz = 1});
  ASSERT_TRUE(opened.line) << opened.message;
  EXPECT_FALSE(readable(opened.line->fd()));
  const EdgeRead r = opened.line->read_edges();
  EXPECT_TRUE(r.edges.empty());
  EXPECT_EQ(r.missed, 0u);
  EXPECT_EQ(r.error, "");
}

TEST(TimerLine, EdgesAtTwoHundredHertzAreOnePeriodApart) {
  const TimerLineOpened opened = make_timer_line({.rate_hz = 200});
  ASSERT_TRUE(opened.line) << opened.message;
  TimerLine& line = *opened.line;
  const std::int64_t start_ns = monotonic_ns();
  const std::int64_t end_ns = start_ns + 500'000'000;
  std::vector<Edge> edges;
  std::uint64_t missed = 0;
  int reads = 0;
  std::size_t in_window = 0;  // edges at or before end_ns: a last read may come a little after it
  while (monotonic_ns() < end_ns) {
    if (!readable(line.fd(), 100)) continue;
    const std::int64_t read_ns = monotonic_ns();
    EdgeRead r = line.read_edges();
    ASSERT_EQ(r.error, "");
    ++reads;
    missed += r.missed;
    for (const Edge& e : r.edges) {
      EXPECT_LE(e.timestamp_ns, read_ns);  // an edge counted has happened
      if (e.timestamp_ns <= end_ns) ++in_window;
      edges.push_back(e);
    }
  }
  std::printf("  200 Hz for 0.5 s: %zu edges in the window (%zu read) in %d reads, %llu missed\n", in_window,
              edges.size(), reads, static_cast<unsigned long long>(missed));
  EXPECT_LE(in_window, 101u);
  EXPECT_GE(in_window, 50u);
  EXPECT_EQ(missed, 0u);
  ASSERT_FALSE(edges.empty());
  EXPECT_EQ(edges.front().timestamp_ns, line.origin_ns() + 5'000'000);  // the first edge is one period in
  for (std::size_t i = 1; i < edges.size(); ++i)
    ASSERT_EQ(edges[i].timestamp_ns - edges[i - 1].timestamp_ns, 5'000'000) << i;
}

TEST(TimerLine, LateReaderGetsEveryEdgeOnTheGrid) {
  // A cap far above 50 ms of edges: this test is about the grid, the cap has its own.
  const TimerLineOpened opened = make_timer_line({.rate_hz = 1000, .max_edges_per_read = 10'000});
  ASSERT_TRUE(opened.line) << opened.message;
  TimerLine& line = *opened.line;
  ASSERT_TRUE(readable(line.fd(), 1000));
  const EdgeRead first = line.read_edges();
  ASSERT_FALSE(first.edges.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const EdgeRead late = line.read_edges();
  std::printf("  1 kHz, 50 ms late: %zu edges, %llu missed (first read %zu)\n", late.edges.size(),
              static_cast<unsigned long long>(late.missed), first.edges.size());
  EXPECT_GE(late.edges.size(), 40u);
  EXPECT_EQ(late.missed, 0u);
  ASSERT_FALSE(late.edges.empty());
  // The late read continues the first one's grid: nothing lost, nothing repeated.
  EXPECT_EQ(late.edges.front().timestamp_ns, first.edges.back().timestamp_ns + 1'000'000);
  for (std::size_t i = 1; i < late.edges.size(); ++i)
    ASSERT_EQ(late.edges[i].timestamp_ns - late.edges[i - 1].timestamp_ns, 1'000'000) << i;
}

TEST(TimerLine, BeyondTheCapTheNewestAreKeptAndTheRestCounted) {
  const TimerLineOpened opened = make_timer_line({.rate_hz = 1000, .max_edges_per_read = 5});
  ASSERT_TRUE(opened.line) << opened.message;
  TimerLine& line = *opened.line;
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  const EdgeRead r = line.read_edges();
  std::printf("  cap 5 after 30 ms at 1 kHz: %zu edges, %llu missed\n", r.edges.size(),
              static_cast<unsigned long long>(r.missed));
  ASSERT_EQ(r.edges.size(), 5u);
  EXPECT_GE(r.missed, 20u);
  // Returned + missed is every expiration: the newest edge's index on the grid.
  const std::int64_t last_index = (r.edges.back().timestamp_ns - line.origin_ns()) / 1'000'000;
  EXPECT_EQ((r.edges.back().timestamp_ns - line.origin_ns()) % 1'000'000, 0);
  EXPECT_EQ(static_cast<std::uint64_t>(last_index), r.edges.size() + r.missed);
}

// ---- virtual line --------------------------------------------------------------------

TEST(VirtualLine, ReadableAfterRaiseAndNotBefore) {
  VirtualLineOpened opened = make_virtual_line();
  ASSERT_TRUE(opened.line) << opened.message;
  VirtualLine& line = *opened.line;
  EXPECT_EQ(line.name(), "virtual");
  EXPECT_FALSE(readable(line.fd()));
  EXPECT_TRUE(line.read_edges().edges.empty());
  line.raise(1'000);
  EXPECT_TRUE(readable(line.fd()));
  const EdgeRead r = line.read_edges();
  ASSERT_EQ(r.edges.size(), 1u);
  EXPECT_EQ(r.edges[0].timestamp_ns, 1'000);
  EXPECT_EQ(r.missed, 0u);
  EXPECT_EQ(r.error, "");
  EXPECT_FALSE(readable(line.fd()));  // drained
}

TEST(VirtualLine, OrderAndTimestampsArePreserved) {
  VirtualLineOpened opened = make_virtual_line();
  ASSERT_TRUE(opened.line) << opened.message;
  const std::vector<std::int64_t> t_ns = {888'889, 1'777'778, 2'666'667, 3'555'556, 3'555'556, 9'000'000};
  for (const std::int64_t t : t_ns) opened.line->raise(t);
  const EdgeRead r = opened.line->read_edges();
  ASSERT_EQ(r.edges.size(), t_ns.size());
  for (std::size_t i = 0; i < t_ns.size(); ++i) EXPECT_EQ(r.edges[i].timestamp_ns, t_ns[i]) << i;
}

TEST(VirtualLine, OverflowDropsTheNewestAndCountsThem) {
  VirtualLineOpened opened = make_virtual_line({.capacity = 4});
  ASSERT_TRUE(opened.line) << opened.message;
  VirtualLine& line = *opened.line;
  for (int i = 1; i <= 10; ++i) line.raise(i * 100);
  EXPECT_TRUE(readable(line.fd()));
  const EdgeRead r = line.read_edges();
  ASSERT_EQ(r.edges.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.edges[i].timestamp_ns, (i + 1) * 100);
  EXPECT_EQ(r.missed, 6u);
  EXPECT_FALSE(readable(line.fd()));
  const EdgeRead again = line.read_edges();
  EXPECT_TRUE(again.edges.empty());
  EXPECT_EQ(again.missed, 0u);  // reported once
  // Room again after the drain.
  line.raise(2'000);
  EXPECT_EQ(line.read_edges().edges.size(), 1u);
  EXPECT_FALSE(make_virtual_line({.capacity = 0}).line);
}

TEST(VirtualLine, ProducerThreadAndPollingConsumerLoseNothing) {
  constexpr int kEdges = 5000;
  VirtualLineOpened opened = make_virtual_line({.capacity = kEdges});
  ASSERT_TRUE(opened.line) << opened.message;
  VirtualLine& line = *opened.line;
  std::thread producer([&line] {
    for (int i = 0; i < kEdges; ++i) line.raise(i);
  });
  std::vector<Edge> got;
  std::uint64_t missed = 0;
  const std::int64_t deadline_ns = monotonic_ns() + 10'000'000'000;
  while (got.size() < static_cast<std::size_t>(kEdges) && monotonic_ns() < deadline_ns) {
    if (!readable(line.fd(), 100)) continue;
    const EdgeRead r = line.read_edges();
    missed += r.missed;
    got.insert(got.end(), r.edges.begin(), r.edges.end());
  }
  producer.join();
  const EdgeRead rest = line.read_edges();
  got.insert(got.end(), rest.edges.begin(), rest.edges.end());
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kEdges));
  EXPECT_EQ(missed, 0u);
  for (int i = 0; i < kEdges; ++i) ASSERT_EQ(got[i].timestamp_ns, i);
  EXPECT_FALSE(readable(line.fd()));
}

}  // namespace
}  // namespace physiod::drivers::gpio
