// Line framer: the parts that need no template (see line_framer.h).
#include "drivers/gas/line_framer.h"

namespace physiod::drivers::gas {

LineFramer::LineFramer(std::size_t max_line_bytes) : max_(max_line_bytes > 0 ? max_line_bytes : 1) {
  line_.reserve(max_);
}

void LineFramer::reset() {
  line_.clear();
  dropped_ = 0;
  utf8_pending_ = 0;
  state_ = Line::clean;
}

bool LineFramer::utf8_ok(std::uint8_t b) {
  if (utf8_pending_ > 0) {
    if (b < utf8_lo_ || b > utf8_hi_) return false;
    --utf8_pending_;
    utf8_lo_ = 0x80;
    utf8_hi_ = 0xbf;
    return true;
  }
  if (b < 0x80) return true;
  utf8_lo_ = 0x80;
  utf8_hi_ = 0xbf;
  if (b >= 0xc2 && b <= 0xdf) {
    utf8_pending_ = 1;
  } else if (b >= 0xe0 && b <= 0xef) {
    utf8_pending_ = 2;
    if (b == 0xe0) utf8_lo_ = 0xa0;  // no overlong 3-byte forms
    if (b == 0xed) utf8_hi_ = 0x9f;  // no UTF-16 surrogates
  } else if (b >= 0xf0 && b <= 0xf4) {
    utf8_pending_ = 3;
    if (b == 0xf0) utf8_lo_ = 0x90;  // no overlong 4-byte forms
    if (b == 0xf4) utf8_hi_ = 0x8f;  // nothing above U+10FFFF
  } else {
    return false;  // a stray continuation byte, C0/C1, or F5..FF
  }
  return true;
}

}  // namespace physiod::drivers::gas
