// model/text/utf8.h: the UTF-8 grammar of RFC 3629 section 4, table-driven, and the
// escaping of outside text for one line.
#include "model/text/utf8.h"

#include <gtest/gtest.h>

#include <string>

namespace physiod::text {
namespace {

struct Utf8Case {
  const char* name;
  std::string bytes;
  std::size_t first_invalid;  // npos: valid
};

TEST(Utf8, FollowsRfc3629Grammar) {
  constexpr std::size_t ok = std::string::npos;
  const Utf8Case cases[] = {
      {"empty", "", ok},
      {"ASCII", "t,vo2_ml_min", ok},
      {"two bytes (U+00E9)", "caf\xC3\xA9", ok},
      {"three bytes (U+20AC)", "\xE2\x82\xAC", ok},
      {"four bytes (U+1F600)", "\xF0\x9F\x98\x80", ok},
      {"highest code point U+10FFFF", "\xF4\x8F\xBF\xBF", ok},
      {"U+FFFD itself", "\xEF\xBF\xBD", ok},
      {"lone 0xFF", "abc\xFF", 3},
      {"lone continuation byte", "a\x80", 1},
      {"overlong NUL (C0 80)", "\xC0\x80", 0},
      {"overlong C1", "\xC1\xBF", 0},
      {"overlong three-byte (E0 80 80)", "\xE0\x80\x80", 0},
      {"overlong four-byte (F0 8F BF BF)", "\xF0\x8F\xBF\xBF", 0},
      {"surrogate U+D800 (ED A0 80)", "x\xED\xA0\x80", 1},
      {"above U+10FFFF (F4 90 80 80)", "\xF4\x90\x80\x80", 0},
      {"F5 lead", "\xF5\x80\x80\x80", 0},
      {"truncated two-byte at the end", "ab\xC3", 2},
      {"truncated three-byte", "\xE2\x82z", 0},
      {"Latin-1 e-acute", "caf\xE9", 3},
  };
  for (const Utf8Case& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(first_invalid_utf8(c.bytes), c.first_invalid);
    EXPECT_EQ(is_valid_utf8(c.bytes), c.first_invalid == ok);
  }
}

TEST(Utf8, EscapesInvalidAndControlBytesForOneLine) {
  EXPECT_EQ(escape_for_line("vo2_ml_min\xff"), "vo2_ml_min\\xff");
  EXPECT_EQ(escape_for_line("a\nb\r\tc\x7f"), "a\\x0ab\\x0d\\x09c\\x7f");
  EXPECT_EQ(escape_for_line("caf\xC3\xA9 \xE2\x82\xAC"), "caf\xC3\xA9 \xE2\x82\xAC") << "valid UTF-8 is kept";
  EXPECT_EQ(escape_for_line("\xC0\x80"), "\\xc0\\x80") << "each byte of an overlong form";
  EXPECT_EQ(quoted("x\xff"), "'x\\xff'");
  // Idempotent: a message escaped where it is made passes the logger unchanged.
  const std::string once = escape_for_line("GET /\xff\x01 HTTP/1.1\r\n");
  EXPECT_EQ(escape_for_line(once), once);
  EXPECT_TRUE(is_valid_utf8(once));
  EXPECT_EQ(once.find('\n'), std::string::npos);
}

TEST(Utf8, EveryByteStringEscapesToValidUtf8) {
  // Each of the 65536 two-byte strings, and each byte after a valid lead: the escaped
  // form is valid UTF-8 without control bytes.
  for (int a = 0; a < 256; ++a) {
    for (int b = 0; b < 256; ++b) {
      const std::string s{static_cast<char>(a), static_cast<char>(b), '\xA0'};
      const std::string e = escape_for_line(s);
      ASSERT_TRUE(is_valid_utf8(e)) << a << " " << b;
      for (unsigned char c : e) ASSERT_TRUE(c >= 0x20 && c != 0x7F) << a << " " << b;
    }
  }
}

}  // namespace
}  // namespace physiod::text
