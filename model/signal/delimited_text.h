// Delimited text (CSV with commas or semicolons, TSV) split into a grid of cells, the
// form in which a gas analyser's export saved as text reaches the layout reader of
// analyser_table.h. Pure: text in, cells out; no file I/O, no locale.
//
// Accepted: a UTF-8 byte-order mark, CRLF or LF line endings, blanks (spaces, tabs that
// are not the delimiter) around fields, fields in double quotes (RFC 4180: "" is one
// quote; the delimiter is literal inside; no line break inside quotes), blank lines
// (kept as empty rows so that row numbers stay line numbers). Refused: an empty text and
// a quoted field without its closing quote (status and line named).
//
// The delimiter is detected: a spreadsheet saved as CSV in a locale with decimal commas
// uses semicolons, so a comma may be either the delimiter or a decimal separator. The
// breath table of every analyser layout has a header cell reading exactly `t` (the time
// column), and that cell is found by exactly one delimiter: the first line on which some
// delimiter yields a field `t` decides (tab, then semicolon, then comma, the one with the
// most fields when several do). Without such a line, the delimiter that splits the first
// non-blank line into the most fields is taken (the layout reader then reports the
// missing `t`).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "model/signal/analyser_table.h"

namespace physiod::signal {

enum class DelimitedStatus { ok, empty, unterminated_quote };

struct DelimitedText {
  DelimitedStatus status = DelimitedStatus::ok;
  std::string message;   // names the line of the error
  std::size_t line = 0;  // 1-based line of the error (0: none)
  char delimiter = ',';  // the delimiter used: ',', ';' or '\t'
  CellGrid grid;         // naming CellNaming::text; every non-empty field is a text cell
};

// Detects the delimiter (see above) and splits.
DelimitedText split_delimited(std::string_view text);
// Splits at the delimiter given.
DelimitedText split_delimited(std::string_view text, char delimiter);
// The delimiter split_delimited(text) would use.
char detect_delimiter(std::string_view text);

// One line split at `delimiter` under the rules above (quotes, blanks around fields);
// `unterminated` when a quoted field has no closing quote. Shared with session_csv.cpp.
struct DelimitedFields {
  std::vector<std::string> fields;
  bool unterminated = false;
};
DelimitedFields split_delimited_line(std::string_view line, char delimiter);

// "comma", "semicolon" or "tab", for messages.
std::string_view delimiter_name(char delimiter);

}  // namespace physiod::signal
