// Resampling onto the 1-s grid: interpolation, hold, and refused inputs.
#include "model/signal/resample.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace physiod::signal {
namespace {

TEST(Resample, LinearInterpolationMatchesTheLineBetweenSamples) {
  const Series s{{0.5, 2.5, 6.0}, {10.0, 20.0, 13.0}};
  const Grid g{0.0, 1.0, 8};
  const Resampled r = interpolate_linear(s, g);
  ASSERT_EQ(r.status, ResampleStatus::ok);
  ASSERT_EQ(r.value.size(), 8u);
  EXPECT_DOUBLE_EQ(r.value[0], 10.0);          // before the first sample: held
  EXPECT_DOUBLE_EQ(r.value[1], 12.5);          // 0.5 -> 2.5: a quarter of the way
  EXPECT_DOUBLE_EQ(r.value[2], 17.5);
  EXPECT_DOUBLE_EQ(r.value[3], 20.0 - 7.0 * 0.5 / 3.5);
  EXPECT_DOUBLE_EQ(r.value[6], 13.0);
  EXPECT_DOUBLE_EQ(r.value[7], 13.0);          // after the last: held
}

TEST(Resample, HoldKeepsEachValueUntilTheNextEvent) {
  const Series s{{0.0, 3.0, 3.5}, {0.0, 2.0, 1.0}};
  const Resampled r = hold_previous(s, Grid{0.0, 1.0, 6});
  ASSERT_EQ(r.status, ResampleStatus::ok);
  EXPECT_EQ(r.value, (std::vector<double>{0, 0, 0, 2, 1, 1}));
}

TEST(Resample, RefusesBadSeries) {
  const Grid g{0.0, 1.0, 3};
  EXPECT_EQ(interpolate_linear(Series{}, g).status, ResampleStatus::empty);
  EXPECT_EQ(interpolate_linear(Series{{0, 0}, {1, 2}}, g).status, ResampleStatus::not_increasing);
  EXPECT_EQ(interpolate_linear(Series{{0, 1}, {1, std::nan("")}}, g).status, ResampleStatus::not_finite);
  EXPECT_EQ(hold_previous(Series{{0, std::numeric_limits<double>::infinity()}, {1, 2}}, g).status,
            ResampleStatus::not_finite);
  EXPECT_EQ(hold_previous(Series{{0, 1}, {1}}, g).status, ResampleStatus::size_mismatch);
}

}  // namespace
}  // namespace physiod::signal
