// The session pipeline's time merge (daemon/session/time_merge.h): two lanes that are
// each in order come out in one time order once the watermark has passed, a late item
// is released with the last release's time (time never goes back) and counted, and an
// IMU batch's samples keep their order.
#include "daemon/session/time_merge.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace physiod::daemon::session {
namespace {

constexpr std::int64_t kMs = 1'000'000;

ImuBatch batch(std::initializer_list<std::int64_t> t_ms) {
  ImuBatch b;
  for (std::int64_t t : t_ms) {
    drivers::imu::ImuSample s;
    s.t_ns = t * kMs;
    s.sequence = static_cast<std::uint64_t>(t);
    b.samples.push_back(s);
  }
  return b;
}

BreathInput breath(std::int64_t t_ms, double vo2) {
  BreathInput b;
  b.breath.received_ns = t_ms * kMs;
  b.breath.vo2_ml_min = vo2;
  return b;
}

// "i<ms>" for an IMU sample, "b<ms>" for a breath, "s<ms>" for a status: the release order.
std::vector<std::string> drain(TimeMerge& m, std::int64_t now_ms) {
  std::vector<std::string> out;
  m.release(now_ms * kMs, [&](const MergedInput& x) {
    const char k = std::holds_alternative<drivers::imu::ImuSample>(x.item) ? 'i'
                   : std::holds_alternative<signal::BreathRecord>(x.item) ? 'b'
                                                                           : 's';
    out.push_back(k + std::to_string(x.t_ns / kMs));
  });
  return out;
}

TEST(TimeMerge, ReleasesBothLanesInTimeOrderBehindTheWatermark) {
  TimeMerge m(250 * kMs);
  m.add(batch({100, 120, 140}));
  m.add(breath(110, 900.0));  // arrives after the batch that holds later samples
  m.add(DeviceStatusInput{"gas", drivers::DeviceState::streaming, "ok", 130 * kMs});
  EXPECT_TRUE(drain(m, 300).empty());  // 300 - 250 = 50 ms: nothing is old enough yet
  EXPECT_EQ(drain(m, 375), (std::vector<std::string>{"i100", "b110", "i120"}));  // up to 125 ms
  EXPECT_EQ(drain(m, 380), (std::vector<std::string>{"s130"}));
  EXPECT_EQ(drain(m, 1000), (std::vector<std::string>{"i140"}));
  EXPECT_EQ(m.late_items(), 0u);
}

TEST(TimeMerge, ALateItemKeepsTimeGoingForwardAndIsCounted) {
  TimeMerge m(250 * kMs);
  m.add(batch({100, 200}));
  EXPECT_EQ(drain(m, 500), (std::vector<std::string>{"i100", "i200"}));
  m.add(breath(150, 800.0));  // its thread stalled past the watermark
  m.add(batch({300}));
  EXPECT_EQ(m.late_items(), 1u);
  EXPECT_EQ(drain(m, 600), (std::vector<std::string>{"b200", "i300"}));  // 150 released as 200
}

TEST(TimeMerge, ReleaseAllEmptiesTheMerge) {
  TimeMerge m(250 * kMs);
  m.add(batch({10, 20}));
  m.add(breath(15, 700.0));
  std::vector<std::int64_t> times;
  m.release_all([&](const MergedInput& x) { times.push_back(x.t_ns / kMs); });
  EXPECT_EQ(times, (std::vector<std::int64_t>{10, 15, 20}));
  EXPECT_TRUE(drain(m, 1'000'000).empty());
}

}  // namespace
}  // namespace physiod::daemon::session
