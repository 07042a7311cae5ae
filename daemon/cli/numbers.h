// Number parsing for physio's command-line options: the whole text must be the number
// (std::from_chars, no locale), finite for doubles.
#pragma once

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

namespace physiod::cli {

inline std::optional<double> to_double(std::string_view s) {
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

inline std::optional<int> to_int(std::string_view s) {
  int v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace physiod::cli
