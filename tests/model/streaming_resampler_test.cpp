// The live 1-s resampler and phase hold (model/signal/streaming_resampler.h): by hand,
// gaps, refusals, and the same bits as the batch interpolate_linear / hold_previous of
// model/signal/resample.h on whippr's example_cosmed record.
#include "model/signal/streaming_resampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "model/signal/resample.h"
#include "tests/support/rng.h"
#include "tests/support/test_data.h"
#include "tests/support/whippr_record.h"

namespace physiod::signal {
namespace {

StreamingResampler make(const StreamingResamplerOptions& o = {}) {
  StreamingResamplerCreated c = StreamingResampler::create(o);
  if (!c.resampler) throw std::runtime_error("refused options: " + c.message);
  return std::move(*c.resampler);
}

TEST(StreamingResampler, InterpolatesBetweenBracketingBreathsByHand) {
  StreamingResampler r = make();
  ResampleFeed f = r.feed(0.5, 10.0);
  EXPECT_EQ(f.status, ResampleFeedStatus::used);
  EXPECT_TRUE(f.points.empty());  // grid point 0 is before the first breath
  EXPECT_EQ(r.next_index(), 1);
  f = r.feed(2.5, 20.0);  // points 1 and 2: a quarter and three quarters of the way
  ASSERT_EQ(f.points.size(), 2u);
  EXPECT_EQ(f.points[0].index, 1);
  EXPECT_DOUBLE_EQ(f.points[0].t_s, 1.0);
  EXPECT_DOUBLE_EQ(f.points[0].value, 12.5);
  EXPECT_DOUBLE_EQ(f.points[1].value, 17.5);
  f = r.feed(2.9, 30.0);  // no grid point in (2.5, 2.9]
  EXPECT_TRUE(f.points.empty());
  f = r.feed(4.0, 8.0);   // points 3 and 4; 4 is the breath itself
  ASSERT_EQ(f.points.size(), 2u);
  EXPECT_DOUBLE_EQ(f.points[0].value, 30.0 - 22.0 * 0.1 / 1.1);
  EXPECT_EQ(f.points[1].value, 8.0);
  // A first breath on a grid point emits it; the grid is k * period.
  StreamingResamplerOptions o;
  o.period_s = 0.5;
  StreamingResampler h = make(o);
  f = h.feed(1.5, 7.0);
  ASSERT_EQ(f.points.size(), 1u);
  EXPECT_EQ(f.points[0].index, 3);
  EXPECT_EQ(f.points[0].value, 7.0);
  f = h.feed(2.5, 9.0);
  ASSERT_EQ(f.points.size(), 2u);
  EXPECT_DOUBLE_EQ(f.points[0].t_s, 2.0);
  EXPECT_DOUBLE_EQ(f.points[0].value, 8.0);
}

TEST(StreamingResampler, AGapLongerThanTheLimitGivesNanPoints) {
  StreamingResampler r = make();  // max gap 20 s
  r.feed(0.0, 100.0);
  ResampleFeed f = r.feed(20.0, 200.0);  // exactly 20 s: interpolated
  ASSERT_EQ(f.points.size(), 20u);
  EXPECT_DOUBLE_EQ(f.points[9].value, 150.0);
  f = r.feed(40.5, 300.0);  // 20.5 s: points 21 to 40 are NaN
  ASSERT_EQ(f.points.size(), 20u);
  for (const GridPoint& p : f.points) EXPECT_TRUE(std::isnan(p.value)) << p.t_s;
  f = r.feed(41.5, 310.0);  // past the gap: interpolation again
  ASSERT_EQ(f.points.size(), 1u);
  EXPECT_DOUBLE_EQ(f.points[0].value, 305.0);
  f = r.feed(70.0, 500.0);  // a gap ending on a grid point: that point has the breath's value
  ASSERT_EQ(f.points.size(), 29u);  // 42 to 70
  EXPECT_TRUE(std::isnan(f.points[27].value));
  EXPECT_EQ(f.points[28].value, 500.0);
  StreamingResamplerOptions o;
  o.max_gap_s = std::numeric_limits<double>::infinity();
  StreamingResampler g = make(o);
  g.feed(0.0, 0.0);
  f = g.feed(1000.0, 1000.0);
  ASSERT_EQ(f.points.size(), 1000u);
  EXPECT_DOUBLE_EQ(f.points[499].value, 500.0);
}

TEST(StreamingResampler, RefusesBadOptionsAndBadBreaths) {
  for (double p : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    StreamingResamplerOptions o;
    o.period_s = p;
    EXPECT_FALSE(StreamingResampler::create(o).resampler.has_value()) << p;
  }
  StreamingResamplerOptions o;
  o.max_gap_s = 0.0;
  EXPECT_FALSE(StreamingResampler::create(o).resampler.has_value());
  EXPECT_FALSE(StreamingResampler::create(o).message.empty());
  StreamingResampler r = make();
  EXPECT_EQ(r.next_index(), std::nullopt);
  EXPECT_EQ(r.feed(std::nan(""), 1.0).status, ResampleFeedStatus::refused);
  EXPECT_EQ(r.feed(1.0, std::nan("")).status, ResampleFeedStatus::refused);
  EXPECT_EQ(r.next_index(), std::nullopt);
  r.feed(1.2, 1.0);
  const ResampleFeed back = r.feed(1.2, 2.0);
  EXPECT_EQ(back.status, ResampleFeedStatus::refused);
  EXPECT_NE(back.message.find("not after"), std::string::npos) << back.message;
  EXPECT_EQ(r.feed(3.0, 3.0).points.size(), 2u);  // from 1.2 still: points 2 and 3
}

using test::whippr_vo2;

// The stream and the batch give the same bits on every grid point from the first breath
// to the last (the batch holds the end values outside; the stream emits none there).
TEST(StreamingResampler, SameBitsAsTheBatchOnWhippr) {
  const Series s = whippr_vo2();
  ASSERT_GT(s.t_s.size(), 700u);
  for (double period : {1.0, 0.2, 2.5}) {
    StreamingResamplerOptions o;
    o.period_s = period;
    o.max_gap_s = std::numeric_limits<double>::infinity();
    StreamingResampler r = make(o);
    std::vector<GridPoint> stream;
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      ResampleFeed f = r.feed(s.t_s[i], s.value[i]);
      ASSERT_EQ(f.status, ResampleFeedStatus::used) << f.message;
      stream.insert(stream.end(), f.points.begin(), f.points.end());
    }
    const long last = static_cast<long>(std::floor(s.t_s.back() / period));
    const Resampled b = interpolate_linear(s, Grid{0.0, period, static_cast<std::size_t>(last + 1)});
    ASSERT_EQ(b.status, ResampleStatus::ok);
    ASSERT_FALSE(stream.empty());
    EXPECT_GE(stream.front().t_s, s.t_s.front());
    EXPECT_LT(stream.front().t_s - period, s.t_s.front());
    EXPECT_EQ(stream.back().index, last);
    for (std::size_t i = 0; i < stream.size(); ++i) {
      const GridPoint& p = stream[i];
      ASSERT_EQ(p.index, stream.front().index + static_cast<long>(i));
      ASSERT_EQ(p.t_s, static_cast<double>(p.index) * period);
      ASSERT_EQ(p.value, b.value[static_cast<std::size_t>(p.index)]) << "period " << period << " t " << p.t_s;
    }
  }
  // With the default 20-s limit the record has no gap: no NaN.
  StreamingResampler r = make();
  std::size_t nan = 0, n = 0;
  for (std::size_t i = 0; i < s.t_s.size(); ++i)
    for (const GridPoint& p : r.feed(s.t_s[i], s.value[i]).points) nan += std::isnan(p.value), ++n;
  EXPECT_EQ(nan, 0u);
  EXPECT_GT(n, 2000u);
}

TEST(PhaseHold, HoldsTheCodeInForceAndMatchesTheBatchHold) {
  PhaseHold h;
  EXPECT_TRUE(std::isnan(h.at(0.0)));  // no change known yet
  EXPECT_TRUE(h.change(10.0, 2.0));
  EXPECT_EQ(h.at(5.0), 2.0);           // before the first change: its code (at rest before)
  EXPECT_TRUE(h.change(20.0, 1.0));
  EXPECT_TRUE(h.change(25.0, 0.0));
  EXPECT_FALSE(h.change(25.0, 2.0));   // not after the previous change
  EXPECT_FALSE(h.change(30.0, std::nan("")));
  EXPECT_EQ(h.at(19.0), 2.0);
  EXPECT_EQ(h.at(20.0), 1.0);          // a change at the grid point is in force there
  EXPECT_EQ(h.at(24.9), 1.0);
  EXPECT_TRUE(std::isnan(h.at(24.0))); // before the previous query
  EXPECT_EQ(h.at(100.0), 0.0);

  // Random changes, queried on the 1-s grid one step behind: the batch hold's values.
  Rng rng(3);
  Series events;
  for (double t = 0.7; t < 600.0; t += 1.0 + 30.0 * rng.uniform()) {
    events.t_s.push_back(t);
    events.value.push_back(static_cast<double>(rng.below(3)));
  }
  const Resampled b = hold_previous(events, Grid{0.0, 1.0, 600});
  ASSERT_EQ(b.status, ResampleStatus::ok);
  PhaseHold g;
  std::size_t e = 0;
  for (std::size_t k = 0; k < 600; ++k) {
    // Changes up to 5 s ahead of the query are already known.
    while (e < events.t_s.size() && events.t_s[e] <= static_cast<double>(k) + 5.0) {
      ASSERT_TRUE(g.change(events.t_s[e], events.value[e]));
      ++e;
    }
    ASSERT_EQ(g.at(static_cast<double>(k)), b.value[k]) << k;
  }
}

}  // namespace
}  // namespace physiod::signal
