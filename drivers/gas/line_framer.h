// Bytes in, text lines out: the framing layer of line-oriented analyser protocols.
// Pure (no I/O): the serial port's reads are fed in as they come, split anywhere.
//
// A line ends at LF, CR or CRLF; empty lines are skipped. A line that holds a byte no
// text protocol sends (a control byte other than TAB, or DEL: what a wrong baud rate or
// line noise produces) is discarded whole, because what is left of it could parse as a
// plausible but wrong record (a truncated time, a shifted field). So is a line that is not
// valid UTF-8 (RFC 3629): analysers write UTF-8 channel names (units such as "°C"), while
// a wrong baud rate turns bytes into random values >= 0x80 that almost never form valid
// sequences. A line longer than the bound is discarded up to its end, so memory stays
// bounded whatever arrives.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace physiod::drivers::gas {

struct LineFramerCounters {
  std::uint64_t bytes = 0;            // every byte fed
  std::uint64_t lines = 0;            // clean lines delivered
  std::uint64_t garbage_lines = 0;    // lines discarded for a control byte
  std::uint64_t overlong_lines = 0;   // lines discarded for their length
  std::uint64_t bytes_discarded = 0;  // bytes of the discarded lines (terminators excluded)
};

class LineFramer {
 public:
  static constexpr std::size_t kDefaultMaxLineBytes = 512;
  explicit LineFramer(std::size_t max_line_bytes = kDefaultMaxLineBytes);

  // Calls on_line(std::string_view) for each complete clean line, in order. The view is
  // valid during the call only.
  template <class OnLine>
  void feed(std::span<const std::uint8_t> bytes, OnLine&& on_line);

  // Forgets a partial line (after a reconnect: its start came from another connection).
  void reset();

  const LineFramerCounters& counters() const { return counters_; }
  std::size_t max_line_bytes() const { return max_; }

 private:
  enum class Line { clean, garbage, overlong };
  static bool is_control(std::uint8_t b) { return (b < 0x20 && b != '\t') || b == 0x7f; }
  // RFC 3629 well-formedness, one byte at a time (overlong forms and surrogates refused
  // by the lead-byte ranges C2..F4 and the E0/ED/F0/F4 second-byte limits).
  bool utf8_ok(std::uint8_t b);
  template <class OnLine>
  void end_line(OnLine& on_line);

  std::size_t max_;
  std::string line_;
  std::size_t dropped_ = 0;  // bytes of the current line not kept in line_
  int utf8_pending_ = 0;     // continuation bytes still expected
  std::uint8_t utf8_lo_ = 0x80, utf8_hi_ = 0xbf;  // range of the next continuation byte
  Line state_ = Line::clean;
  LineFramerCounters counters_;
};

template <class OnLine>
void LineFramer::end_line(OnLine& on_line) {
  if (state_ == Line::garbage) ++counters_.garbage_lines;
  if (state_ == Line::overlong) ++counters_.overlong_lines;
  if (state_ == Line::clean && utf8_pending_ > 0) {  // a sequence cut by the line end
    ++counters_.garbage_lines;
    counters_.bytes_discarded += line_.size();
  } else if (state_ == Line::clean && !line_.empty()) {
    ++counters_.lines;
    on_line(std::string_view(line_));
  }
  if (state_ != Line::clean) counters_.bytes_discarded += line_.size() + dropped_;
  line_.clear();
  dropped_ = 0;
  utf8_pending_ = 0;
  state_ = Line::clean;
}

template <class OnLine>
void LineFramer::feed(std::span<const std::uint8_t> bytes, OnLine&& on_line) {
  counters_.bytes += bytes.size();
  for (const std::uint8_t b : bytes) {
    if (b == '\n' || b == '\r') {
      end_line(on_line);
      continue;
    }
    if (state_ == Line::clean && (is_control(b) || !utf8_ok(b))) state_ = Line::garbage;
    if (state_ == Line::clean && line_.size() >= max_) state_ = Line::overlong;
    if (state_ == Line::clean) {
      line_.push_back(static_cast<char>(b));
    } else {
      ++dropped_;
    }
  }
}

}  // namespace physiod::drivers::gas
