// The session CSV of DESIGN.md ("Session CSV" contract): parsing, putting one input and
// one output channel onto the regular identification grid, and formatting.
// Pure: text in (std::string_view), value types out; no file I/O.
//
// Format: a header row, comma separated; a `t` column (seconds from session start, any
// position) and one column per channel. Rows may be sparse: an empty cell means "no
// sample of that channel at this time" (an input change event, or one breath).
// Accepted: CRLF line endings, a UTF-8 byte-order mark, spaces or tabs around cells,
// fields in double quotes (RFC 4180: "" is a quote, no line breaks inside quotes),
// blank lines (skipped). Refused, with the line and the column named: a missing `t`
// column, empty or duplicate column names, a row with the wrong number of cells, an
// empty `t` cell, a cell that is not a number, NaN or infinity, time going backwards.
//
// Text columns: the columns named in kTextColumns hold text (the phase's name beside its
// code, a breath's verdict and flags): their cells are kept as text, never read as numbers,
// so that an export with them reads as it is. Every other column holds numbers.
//
// Equal times: `t` must be non-decreasing, and consecutive rows may share a time (an
// exporter may write an input change and a breath at the same second as two rows).
// What is refused is two values of the SAME channel at the same time: it is ambiguous
// which one holds, and a Series needs strictly increasing times.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "model/signal/resample.h"

namespace physiod::signal {

enum class CsvStatus {
  ok,
  empty,              // no header (empty file, or only blank lines / a BOM)
  bad_header,         // a column without a name, a name that is not UTF-8, or one the format cannot carry
  no_time_column,     // no `t` column
  duplicate_column,   // two columns with one name
  no_rows,            // a header and no data rows
  bad_row_length,     // a row with more or fewer cells than the header
  unterminated_quote, // a quoted field without its closing quote
  empty_time,         // a row without a `t` value
  not_numeric,
  not_finite,         // NaN or infinity
  time_backwards,     // t smaller than the previous row's
  duplicate_sample,   // a channel with two values at one time
};

// One channel of a session: its column name and its non-empty cells.
struct Channel {
  std::string name;
  Series series;  // t_s strictly increasing, seconds from session start
};

// The columns of text (DESIGN.md "Session CSV": phase_name beside phase; a breath's
// verdict and its flags in an export).
inline constexpr std::string_view kTextColumns[] = {"phase_name", "verdict", "flags"};
bool is_text_column(std::string_view name);

// A text column's non-empty cells.
struct TextChannel {
  std::string name;
  std::vector<double> t_s;  // strictly increasing
  std::vector<std::string> value;
};

struct SessionCsv {
  CsvStatus status = CsvStatus::ok;
  std::string message;       // names the line and column of the first error
  std::size_t line = 0;      // 1-based physical line of the error (0: none)
  std::string column;        // column of the error, when there is one

  std::vector<Channel> channels;  // header order, `t` and the text columns excluded
  std::vector<TextChannel> texts;  // the text columns, header order
  std::size_t rows = 0;           // data rows
  double t_first_s = 0.0;         // time of the first and last data row
  double t_last_s = 0.0;

  const Channel* find(std::string_view name) const;
  std::vector<std::string> column_names() const;  // `t` excluded
  // "a, b, c" (or "none"): for messages naming what a file does hold.
  std::string column_list() const;
};

SessionCsv parse_session_csv(std::string_view text);

// ---------------------------------------------------------------------------------------
// One input and one output channel on a regular grid (the 1-s grid of identification).
// The input is an event channel, held until its next value (hold_previous); the output
// is sampled (one value per breath, 2 to 4 s apart and irregular), interpolated linearly
// (interpolate_linear). The grid starts at the first time where both channels have a
// value (session time need not start at 0) and ends at the last output sample: nothing
// is extrapolated except the input's hold.

enum class GridStatus { ok, empty_input, empty_output, no_overlap, bad_step, resample_failed };

struct GriddedPair {
  GridStatus status = GridStatus::ok;
  std::string message;
  Grid grid;                   // grid.at(k) is the session time of sample k
  std::vector<double> input;   // grid.n values each; output empty from grid_input
  std::vector<double> output;
};

GriddedPair grid_input_output(const Series& input, const Series& output, double step_s = 1.0);

// The input alone (prediction without a measured output): from the input's first event
// to t_end_s (the end of the record), held.
GriddedPair grid_input(const Series& input, double t_end_s, double step_s = 1.0);

// ---------------------------------------------------------------------------------------
// Formatting. Rows are the union of the channels' sample times in increasing order; a
// channel without a sample at a row's time gets an empty cell. Numbers are written in
// the shortest form that reads back to the same double, so parse(format(x)) == x.
// Names that need it are quoted. Refused: an empty name, `t`, a duplicate, a line break
// in a name, times not strictly increasing, lengths that differ, NaN or infinity.

struct CsvText {
  CsvStatus status = CsvStatus::ok;
  std::string message;
  std::string text;
};

CsvText format_session_csv(const std::vector<Channel>& channels);
// With text columns after the numbers (each named in kTextColumns; a cell holding a
// comma, a quote or a line break is quoted as RFC 4180 does, a line break refused).
CsvText format_session_csv(const std::vector<Channel>& channels, const std::vector<TextChannel>& texts);

}  // namespace physiod::signal
