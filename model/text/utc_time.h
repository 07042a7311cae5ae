// UTC instants as text, the one spelling of the tree: "2026-12-17T08:00:00Z" (RFC 3339's
// profile of ISO 8601, whole seconds, 'Z'). Every stored and reported UTC is written by
// utc_text; what a client sends (a session's client_utc) is read by parse_utc_text.
// Pure: it formats and parses a given instant and reads no clock.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace physiod::text {

// `t` in UTC to the second (a fraction is dropped, not rounded: a stored second never
// lies ahead of the instant it names).
std::string utc_text(std::chrono::system_clock::time_point t);

// An RFC 3339 date-time (section 5.6): "YYYY-MM-DDTHH:MM:SS", an optional fraction of up
// to 9 digits, then 'Z' or a numeric offset "+HH:MM" / "-HH:MM"; 't' and 'z' as the RFC
// allows. A leap second (:60), an impossible date and an instant system_clock cannot hold
// (its nanoseconds reach from 1678 to 2262) are refused. None when `s` is not one.
std::optional<std::chrono::system_clock::time_point> parse_utc_text(std::string_view s);

}  // namespace physiod::text
