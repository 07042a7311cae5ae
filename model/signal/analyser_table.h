// Breath-by-breath exports of portable gas analysers (COSMED, CORTEX): the breath table
// found in a grid of cells (a worksheet, or delimited text split into fields), its columns
// mapped and its times and numbers parsed into breaths, and the breaths turned into the
// channels of the session CSV (DESIGN.md "Session CSV"). Pure: the grid is given
// (daemon/import/ reads the files); no I/O.
//
// Layouts, as found in whippr's example exports (data/whippr/):
//  COSMED (example_cosmed.xlsx, ramp_cosmed.xlsx): subject metadata in the left-hand
//   columns (labels such as "Weight (Kg):" with their values beside them); the breath
//   table starts at the column headed `t` in the header row (row 1), the row below holds
//   units ("hh:mm:ss", "ml/min", "---" for none), then a row that is blank in the table's
//   columns, then one row per breath. `t` is text "hh:mm:ss". Columns read: t, Rf (b/min),
//   VT (l), VE (l/min), VO2 (ml/min), VCO2 (ml/min), HR (bpm).
//  CORTEX (step_cortex.xlsx): blocks of metadata rows on top (rows 2 to 50); the header
//   row (row 53) starts with `t` in column A, units below ("hh:mm:ss.z", "l/min"), then
//   one row per breath. `t` is text "hh:mm:ss,z" (decimal comma). Columns read: t, VT (l),
//   AF (1/min: breathing frequency), V'E (BTPS) (l/min), V'O2 (STPD) (l/min), V'CO2
//   (l/min), HF (1/min: heart rate); "-" marks a value not measured.
// Header names are compared exactly after trimming blanks and dropping a trailing
// qualifier in parentheses ("V'O2 (STPD)" is "V'O2"). The header row is the first row
// with a cell `t` and, right of it, the VO2 column of the format asked for (either one
// for automatic detection, which names the format it found). VO2 is required; the other
// columns are read when present.
//
// Cells and values:
//  - The row under the header is a units row when its `t` cell is text that is not a
//    time. Units convert to the session CSV's (ml/min, l, l/min, 1/min); an empty unit or
//    "---" means the format's unit above; a unit not listed is refused rather than
//    guessed. Power-of-ten conversions (l/min -> ml/min) shift the decimal exponent of
//    the number as written, so "0.298" l/min is exactly 298 ml/min.
//  - A row whose cells in the table's columns are all empty is skipped (COSMED's row 3).
//  - Numbers: a decimal point or a decimal comma ("8,075" when no point is present), an
//    optional exponent. An empty cell or "-" is a value not measured. Anything else in a
//    column read, NaN or infinity included, is refused, naming the cell.
//  - Times (`t`): text "h:mm:ss", "m:ss" with an optional fraction after '.' or ','
//    (minutes and seconds below 60), or a number: a number the sheet formats as a time
//    (CellKind::date_time), or any number in a column whose unit is a clock format such
//    as "hh:mm:ss", is Excel's fraction of a day (ECMA-376 Part 1, 18.17.4.1: the serial
//    date-time's fraction is the time of day): seconds = value x 86400, rounded to the
//    millisecond, the resolution of Excel's time values (a day fraction in a double is
//    good to ~1e-11 s, so a time typed to the millisecond comes back exactly). Other
//    numbers are seconds ("s", "sec", or no unit) or minutes ("min").
//  - `t` must not decrease; equal times are allowed here (a 1-s clock gives two breaths
//    the same time when breathing is faster than 60/min: ramp_cosmed.xlsx at 15:05) and
//    merged by breath_channels.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/signal/breath_record.h"
#include "model/signal/session_csv.h"

namespace physiod::signal {

// ---------------------------------------------------------------------------------------
// The grid.

enum class CellKind {
  empty,
  text,       // a string: a sheet's shared or inline string, any field of delimited text
  number,     // a number as the sheet stores it (decimal point, optional exponent)
  date_time,  // a number the sheet formats as a date or time: days, fraction = time of day
};

struct Cell {
  CellKind kind = CellKind::empty;
  std::string text;  // the characters of the cell (a number: as written in the file)
};

// How messages name a cell: a worksheet's A1 reference ("cell N57") or a text file's line
// and field ("line 57, field 14").
enum class CellNaming { spreadsheet, text };

// rows[i] is source row i + 1 (worksheet row, or text line); rows[i][j] is column j + 1.
// A row may be shorter than others: its missing cells are empty.
struct CellGrid {
  std::vector<std::vector<Cell>> rows;
  CellNaming naming = CellNaming::spreadsheet;
};

// "A", "B", ..., "Z", "AA", ... for 1-based column numbers (ECMA-376 Part 1, 18.3.1.4).
std::string column_letters(std::size_t column);

// ---------------------------------------------------------------------------------------
// Single values (exposed for tests).

enum class DecimalStatus { ok, not_numeric, not_finite };

struct Decimal {
  DecimalStatus status = DecimalStatus::ok;
  double value = 0.0;
};

// A decimal number (point, or a comma when no point is present; optional sign and
// exponent), multiplied by 10^exponent_shift exactly as a decimal shift.
Decimal parse_decimal(std::string_view text, int exponent_shift = 0);

// "h:mm:ss", "hh:mm:ss", "m:ss", "mm:ss", each with an optional fraction after '.' or ','
// (up to 9 digits); seconds from 0:00. nullopt when the text is not such a time.
std::optional<double> parse_clock_time(std::string_view text);

// ---------------------------------------------------------------------------------------
// The breath table.

enum class AnalyserFormat { automatic, cosmed, cortex };

std::string_view format_name(AnalyserFormat format);  // "auto", "COSMED", "CORTEX"
// "cosmed", "cortex", "auto" (the --format values).
std::optional<AnalyserFormat> parse_analyser_format(std::string_view text);

enum class BreathTableStatus {
  ok,
  empty,             // no cell at all
  no_time_column,    // no cell headed `t`
  no_vo2_column,     // a `t` header without a VO2 column of any known format
  wrong_format,      // the table is of the other format than the one asked for
  duplicate_column,  // a column read appears twice in the header
  bad_unit,          // a unit the reader does not convert
  no_breaths,        // a header and no breath rows
  bad_time,          // an empty or unreadable `t` cell
  not_numeric,
  not_finite,  // NaN or infinity
  time_backwards,
};

// A column of the header that is read.
struct BreathTableColumn {
  BreathQuantity quantity = BreathQuantity::vo2_ml_min;
  std::size_t column = 0;  // 1-based
  std::string header;      // as written, e.g. "V'O2 (STPD)"
  std::string unit;        // as written in the units row ("" when none)
};

struct BreathTableOptions {
  AnalyserFormat format = AnalyserFormat::automatic;
};

struct BreathTable {
  BreathTableStatus status = BreathTableStatus::ok;
  std::string message;  // names the cell (or row) of the first error
  std::size_t row = 0;  // 1-based row and column of the error (0: none)
  std::size_t column = 0;

  AnalyserFormat format = AnalyserFormat::automatic;  // the layout read (detected for auto)
  CellNaming naming = CellNaming::spreadsheet;        // the grid's, for messages
  std::size_t header_row = 0;                         // 1-based
  std::size_t units_row = 0;                          // 0: none
  std::size_t time_column = 0;                        // 1-based
  std::string time_unit;                              // as written ("" when none)
  std::vector<BreathTableColumn> columns;             // the columns read, in BreathQuantity order
  // The breaths in source order, t_s non-decreasing: t_s is the export's time (the
  // analyser's clock, the only one an export has); HR 0 kept as written (see
  // breath_channels). rows[i] is breaths[i]'s 1-based source row.
  std::vector<BreathRecord> breaths;
  std::vector<std::size_t> rows;

  const BreathTableColumn* find(BreathQuantity q) const;
};

BreathTable read_breath_table(const CellGrid& grid, const BreathTableOptions& options = {});

// ---------------------------------------------------------------------------------------
// Breaths -> session CSV channels.
//
// One row per distinct time. Breaths sharing a time are merged: each channel is the mean
// of the values the breaths have (the session CSV cannot hold two samples of a channel at
// one time, and the source's clock cannot order them). Heart rate 0 is the analyser's "no
// signal" (example_cosmed.xlsx has no HR belt: its HR column is all zeros): such a value
// is no sample, and an HR column without any non-zero value gives no hr_bpm channel, both
// said in `notes`. Channels, in this order, when the source has values: vo2_ml_min,
// vco2_ml_min, hr_bpm, rf_bpm, vt_l, ve_l_min, then with a body mass vo2_ml_min_kg and
// vco2_ml_min_kg (value / mass).

struct BreathChannelOptions {
  std::optional<double> mass_kg;  // positive and finite when given
};

enum class BreathChannelStatus { ok, bad_mass, no_breaths };

struct BreathChannels {
  BreathChannelStatus status = BreathChannelStatus::ok;
  std::string message;
  std::vector<Channel> channels;   // `t` excluded; format_session_csv writes them
  std::size_t rows = 0;            // distinct times
  std::size_t merged_breaths = 0;  // breaths folded into another one at the same time
  double t_first_s = 0.0;
  double t_last_s = 0.0;
  std::vector<std::string> notes;  // one sentence each, for the summary

  const Channel* find(std::string_view name) const;
};

BreathChannels breath_channels(const BreathTable& table, const BreathChannelOptions& options = {});

}  // namespace physiod::signal
