// A breath as stored and back (daemon/session/stored_breath.h): every value and flag the
// record carries survives, the receive time is the caller's, the analyser's time is kept
// beside the session's, and the verdict is the one given.
#include "daemon/session/stored_breath.h"

#include <gtest/gtest.h>

namespace physiod::daemon::session {
namespace {

TEST(StoredBreath, RoundTripsEveryValueAndFlag) {
  signal::BreathRecord b;
  b.t_s = 1234.5;
  b.received_ns = 99;
  b.vo2_ml_min = 1501.25;
  b.vco2_ml_min = 1302.5;
  b.hr_bpm = 141.0;
  b.rf_bpm = 31.0;
  b.vt_l = 1.75;
  b.ve_l_min = 54.25;
  b.rer = 0.87;
  b.feo2_pct = 16.5;
  b.feco2_pct = 4.25;
  b.flags = {"hr_bpm 312 outside 25..250", "t_s went backwards (3 after 4)"};
  const db::StoredBreath s = stored_breath(b, 7, 42, 12.5, db::BreathVerdict::outlier);
  EXPECT_EQ(s.session_id, 7);
  EXPECT_EQ(s.seq, 42);
  EXPECT_EQ(s.t_s, 12.5);
  EXPECT_EQ(s.analyser_t_s, 1234.5);
  EXPECT_EQ(s.verdict, db::BreathVerdict::outlier);
  const signal::BreathRecord back = breath_record(s, 12'500'000'000);
  EXPECT_EQ(back.received_ns, 12'500'000'000);
  EXPECT_EQ(back.t_s, b.t_s);
  EXPECT_EQ(back.vo2_ml_min, b.vo2_ml_min);
  EXPECT_EQ(back.vco2_ml_min, b.vco2_ml_min);
  EXPECT_EQ(back.hr_bpm, b.hr_bpm);
  EXPECT_EQ(back.rf_bpm, b.rf_bpm);
  EXPECT_EQ(back.vt_l, b.vt_l);
  EXPECT_EQ(back.ve_l_min, b.ve_l_min);
  EXPECT_EQ(back.rer, b.rer);
  EXPECT_EQ(back.feo2_pct, b.feo2_pct);
  EXPECT_EQ(back.feco2_pct, b.feco2_pct);
  EXPECT_EQ(back.flags, b.flags);
  // A missing value stays missing.
  signal::BreathRecord empty;
  empty.vo2_ml_min = 800.0;
  const signal::BreathRecord e = breath_record(stored_breath(empty, 1, 1, 0.0, db::BreathVerdict::kept), 0);
  EXPECT_FALSE(e.hr_bpm);
  EXPECT_FALSE(e.vco2_ml_min);
  EXPECT_EQ(e.vo2_ml_min, 800.0);
}

}  // namespace
}  // namespace physiod::daemon::session
