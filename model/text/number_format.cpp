// Numbers as text (see number_format.h).
#include "model/text/number_format.h"

#include <array>
#include <charconv>

namespace physiod::text {
namespace {

// Room for the longest fixed form of a double: 309 integer digits, a sign, the point
// and 17 decimals.
constexpr std::size_t kBuffer = 340;

template <class... Format>
std::string to_text(double v, Format... format) {
  std::array<char, kBuffer> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v, format...);
  return ec == std::errc() ? std::string(buf.data(), end) : std::string("?");
}

}  // namespace

std::string shortest(double v) { return to_text(v); }
std::string fixed(double v, int decimals) { return to_text(v, std::chars_format::fixed, decimals); }
std::string significant(double v, int digits) { return to_text(v, std::chars_format::general, digits); }

}  // namespace physiod::text
