// UTC text (see utc_time.h), on C++20's civil calendar (std::chrono::year_month_day).
#include "model/text/utc_time.h"

#include <cstdio>

namespace physiod::text {
namespace {

using namespace std::chrono;

// `n` decimal digits of s at `at` as a number; none when any is not a digit.
std::optional<int> digits(std::string_view s, std::size_t at, std::size_t n) {
  if (at + n > s.size()) return std::nullopt;
  int v = 0;
  for (std::size_t i = at; i < at + n; ++i) {
    if (s[i] < '0' || s[i] > '9') return std::nullopt;
    v = v * 10 + (s[i] - '0');
  }
  return v;
}

}  // namespace

std::string utc_text(system_clock::time_point t) {
  const sys_days day = floor<days>(t);
  const year_month_day ymd(day);
  const hh_mm_ss<seconds> hms(floor<seconds>(t) - day);
  char buf[48];  // "-32768-12-31T23:59:59Z" and what the compiler cannot rule out
  std::snprintf(buf, sizeof buf, "%04d-%02u-%02uT%02d:%02d:%02dZ", static_cast<int>(ymd.year()),
                static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()),
                static_cast<int>(hms.hours().count()), static_cast<int>(hms.minutes().count()),
                static_cast<int>(hms.seconds().count()));
  return buf;
}

std::optional<system_clock::time_point> parse_utc_text(std::string_view s) {
  // "YYYY-MM-DDTHH:MM:SS": fixed positions.
  const auto y = digits(s, 0, 4), mo = digits(s, 5, 2), d = digits(s, 8, 2);
  const auto h = digits(s, 11, 2), mi = digits(s, 14, 2), se = digits(s, 17, 2);
  if (!y || !mo || !d || !h || !mi || !se || s[4] != '-' || s[7] != '-' || (s[10] != 'T' && s[10] != 't') ||
      s[13] != ':' || s[16] != ':')
    return std::nullopt;
  const year_month_day date{year{*y}, month{static_cast<unsigned>(*mo)}, day{static_cast<unsigned>(*d)}};
  if (!date.ok() || *h > 23 || *mi > 59 || *se > 59) return std::nullopt;
  std::size_t at = 19;
  nanoseconds fraction{0};
  if (at < s.size() && s[at] == '.') {
    ++at;
    std::size_t n = 0;
    long long scaled = 0;
    while (at < s.size() && s[at] >= '0' && s[at] <= '9') {
      if (++n > 9) return std::nullopt;
      scaled = scaled * 10 + (s[at++] - '0');
    }
    if (n == 0) return std::nullopt;
    for (std::size_t i = n; i < 9; ++i) scaled *= 10;
    fraction = nanoseconds{scaled};
  }
  minutes offset{0};
  if (at < s.size() && (s[at] == 'Z' || s[at] == 'z')) {
    ++at;
  } else if (at < s.size() && (s[at] == '+' || s[at] == '-')) {
    const auto oh = digits(s, at + 1, 2), om = digits(s, at + 4, 2);
    if (!oh || !om || s[at + 3] != ':' || *oh > 23 || *om > 59) return std::nullopt;
    offset = hours{*oh} + minutes{*om};
    if (s[at] == '-') offset = -offset;
    at += 6;
  } else {
    return std::nullopt;
  }
  if (at != s.size()) return std::nullopt;
  // Local time minus its offset is UTC (RFC 3339 section 4.2), in whole seconds first:
  // 64-bit seconds hold any four-digit year, the clock's nanoseconds only 1678 to 2262.
  const sys_seconds whole = sys_days{date} + hours{*h} + minutes{*mi} + seconds{*se} - offset;
  constexpr seconds kClockReach = duration_cast<seconds>(system_clock::duration::max()) - seconds{1};
  if (whole.time_since_epoch() > kClockReach || whole.time_since_epoch() < -kClockReach) return std::nullopt;
  return time_point_cast<system_clock::duration>(whole) + duration_cast<system_clock::duration>(fraction);
}

}  // namespace physiod::text
