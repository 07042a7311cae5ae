// Text that came from outside (a request target, a header, a CSV column name, a device's
// line) on its way into JSON or a log line. JSON (RFC 8259 section 8.1) must be UTF-8 and
// a log line must stay one line, so such text is made safe by construction here, in one
// place, instead of by each caller. Pure functions, no allocation beyond the result.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace physiod::text {

// The length of the valid UTF-8 sequence at the start of `s` (1..4), or 0 when the first
// byte does not start one: RFC 3629 section 4's grammar, so overlong forms, surrogates
// (U+D800..U+DFFF) and code points above U+10FFFF are invalid.
std::size_t utf8_sequence_length(std::string_view s);

// True when every byte of `s` belongs to a valid UTF-8 sequence.
bool is_valid_utf8(std::string_view s);

// The byte offset of the first byte that is not valid UTF-8, or npos.
std::size_t first_invalid_utf8(std::string_view s);

// `s` for one log line or message that names an outside value: valid UTF-8 kept, each
// invalid byte and each control byte (C0, DEL) written as \xNN, so the line stays one
// line of UTF-8 and the bytes can be told. Idempotent (a backslash is kept as it is), so
// a message escaped where it is made passes unchanged through the logger's escaping.
std::string escape_for_line(std::string_view s);

// 'escape_for_line(s)' in single quotes: how a message names an outside value (a column
// name, a cell, a key).
std::string quoted(std::string_view s);

}  // namespace physiod::text
