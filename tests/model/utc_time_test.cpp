// UTC text (model/text/utc_time.h): the stored spelling, and RFC 3339 read back, checked
// against instants built from the civil calendar and against POSIX time values.
#include "model/text/utc_time.h"

#include <gtest/gtest.h>

namespace {

using namespace std::chrono;
using physiod::text::parse_utc_text;
using physiod::text::utc_text;

TEST(UtcTime, WritesRfc3339ToTheSecondAndDropsTheFraction) {
  EXPECT_EQ(utc_text(sys_days{year{2026} / 12 / 17} + 8h + 5min + 3s), "2026-12-17T08:05:03Z");
  EXPECT_EQ(utc_text(sys_days{year{2026} / 12 / 17} + 8h + 5min + 3s + 999ms), "2026-12-17T08:05:03Z");
  EXPECT_EQ(utc_text(system_clock::time_point{}), "1970-01-01T00:00:00Z");
  // 2000-02-29 (a leap day of a century leap year); 1709251200 s after the epoch is
  // 2024-03-01T00:00:00Z (date -u -d @1709251200).
  EXPECT_EQ(utc_text(sys_days{year{2000} / 2 / 29}), "2000-02-29T00:00:00Z");
  EXPECT_EQ(utc_text(system_clock::time_point{seconds{1709251200}}), "2024-03-01T00:00:00Z");
}

TEST(UtcTime, ReadsWhatItWritesAndEveryRfc3339Form) {
  const auto t = sys_days{year{2026} / 12 / 18} + 9h + 30min;
  for (const char* s : {"2026-12-18T09:30:00Z", "2026-12-18t09:30:00z", "2026-12-18T10:30:00+01:00",
                        "2026-12-18T04:00:00-05:30", "2026-12-18T09:30:00.000Z"}) {
    const auto p = parse_utc_text(s);
    ASSERT_TRUE(p) << s;
    EXPECT_EQ(*p, t) << s;
  }
  const auto fraction = parse_utc_text("2026-12-18T09:30:00.123456789Z");
  ASSERT_TRUE(fraction);
  EXPECT_EQ(duration_cast<nanoseconds>(*fraction - t).count(), 123456789);
  EXPECT_EQ(parse_utc_text("2026-12-18T09:30:00.5Z").value() - t, 500ms);
  EXPECT_EQ(*parse_utc_text(utc_text(t)), t);
  EXPECT_EQ(utc_text(*parse_utc_text("2261-12-31T23:59:59Z")), "2261-12-31T23:59:59Z");
  EXPECT_EQ(utc_text(*parse_utc_text("1700-01-01T00:00:00Z")), "1700-01-01T00:00:00Z");
}

TEST(UtcTime, RefusesWhatIsNotAnInstant) {
  for (const char* s : {"", "2026-12-18", "2026-12-18 09:30:00Z", "2026-12-18T09:30:00", "2026-02-29T00:00:00Z",
                        "2026-13-01T00:00:00Z", "2026-12-32T00:00:00Z", "2026-12-18T24:00:00Z",
                        "2026-12-18T09:60:00Z", "2026-12-18T09:30:60Z", "2026-12-18T09:30:00.Z",
                        "2026-12-18T09:30:00.1234567890Z", "2026-12-18T09:30:00+0100", "2026-12-18T09:30:00Z ",
                        "2026-12-18T09:30:00+24:00", "2O26-12-18T09:30:00Z", "1765962000",
                        // Beyond system_clock's nanoseconds (the HTTP fuzzer's find: a
                        // signed overflow in the conversion before this check).
                        "2426-12-18T10:30:00.24+01:00", "1677-01-01T00:00:00Z", "9999-12-31T23:59:59Z"})
    EXPECT_FALSE(parse_utc_text(s)) << s;
}

}  // namespace
