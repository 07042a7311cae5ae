// Gas-analyser breath tables: finding the table in a grid of cells, mapping its columns,
// parsing its times and numbers, and turning the breaths into session CSV channels (see
// the header for the layouts and every choice made about cells, units and times).
#include "model/signal/analyser_table.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <system_error>

#include "model/text/utf8.h"
#include "model/text/number_format.h"

namespace physiod::signal {
namespace {

constexpr std::string_view kTimeHeader = "t";
constexpr double kSecondsPerDay = 86400.0;
// Excel keeps times to the millisecond; a day fraction is rounded to that.
constexpr double kMillisecondsPerSecond = 1000.0;

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

char lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

bool equal_nocase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

std::string quote(std::string_view s) { return text::quoted(s); }

// "V'O2 (STPD)" -> "V'O2": the trailing qualifier in parentheses dropped, blanks trimmed.
std::string_view header_key(std::string_view name) {
  name = trim(name);
  if (name.size() > 2 && name.back() == ')') {
    const std::size_t open = name.rfind('(');
    if (open != std::string_view::npos && open > 0) {
      const std::string_view base = trim(name.substr(0, open));
      if (!base.empty()) return base;
    }
  }
  return name;
}

// ---------------------------------------------------------------------------------------
// Formats: the header of each quantity and the unit it has when the units row says none.

struct Unit {
  std::string_view text;
  int exponent_shift;  // value in the session CSV's unit = value x 10^shift
};

// Accepted units per quantity (compared without regard to case).
constexpr Unit kFlowUnits[] = {{"ml/min", 0}, {"l/min", 3}};
constexpr Unit kRateUnits[] = {{"bpm", 0},  {"b/min", 0}, {"br/min", 0},    {"1/min", 0},
                               {"/min", 0}, {"min-1", 0}, {"beats/min", 0}, {"breaths/min", 0}};
constexpr Unit kVolumeUnits[] = {{"l", 0}, {"ml", -3}};
constexpr Unit kVentilationUnits[] = {{"l/min", 0}, {"ml/min", -3}};

struct UnitList {
  const Unit* begin_;
  const Unit* end_;
  const Unit* begin() const { return begin_; }
  const Unit* end() const { return end_; }
};

template <std::size_t N>
constexpr UnitList units_of(const Unit (&a)[N]) {
  return {a, a + N};
}

UnitList accepted_units(BreathQuantity q) {
  switch (q) {
    case BreathQuantity::vo2_ml_min:
    case BreathQuantity::vco2_ml_min:
      return units_of(kFlowUnits);
    case BreathQuantity::hr_bpm:
    case BreathQuantity::rf_bpm:
      return units_of(kRateUnits);
    case BreathQuantity::vt_l:
      return units_of(kVolumeUnits);
    case BreathQuantity::ve_l_min:
      return units_of(kVentilationUnits);
  }
  return units_of(kFlowUnits);
}

struct ColumnSpec {
  BreathQuantity quantity;
  std::string_view header;  // header_key of the column's name
  int default_shift;        // the format's unit when the export states none
};

constexpr ColumnSpec kCosmedColumns[] = {
    {BreathQuantity::vo2_ml_min, "VO2", 0}, {BreathQuantity::vco2_ml_min, "VCO2", 0},
    {BreathQuantity::hr_bpm, "HR", 0},      {BreathQuantity::rf_bpm, "Rf", 0},
    {BreathQuantity::vt_l, "VT", 0},        {BreathQuantity::ve_l_min, "VE", 0},
};
constexpr ColumnSpec kCortexColumns[] = {
    {BreathQuantity::vo2_ml_min, "V'O2", 3}, {BreathQuantity::vco2_ml_min, "V'CO2", 3},
    {BreathQuantity::hr_bpm, "HF", 0},       {BreathQuantity::rf_bpm, "AF", 0},
    {BreathQuantity::vt_l, "VT", 0},         {BreathQuantity::ve_l_min, "V'E", 0},
};

struct FormatSpec {
  AnalyserFormat format;
  const ColumnSpec* begin_;
  const ColumnSpec* end_;
  const ColumnSpec* begin() const { return begin_; }
  const ColumnSpec* end() const { return end_; }
  std::string_view vo2_header() const { return begin_->header; }  // VO2 comes first
};

constexpr FormatSpec kFormats[] = {
    {AnalyserFormat::cosmed, kCosmedColumns, kCosmedColumns + std::size(kCosmedColumns)},
    {AnalyserFormat::cortex, kCortexColumns, kCortexColumns + std::size(kCortexColumns)},
};

const FormatSpec& spec_of(AnalyserFormat f) { return f == AnalyserFormat::cortex ? kFormats[1] : kFormats[0]; }

// ---------------------------------------------------------------------------------------
// Grid access and cell names.

const Cell* cell_at(const CellGrid& g, std::size_t row, std::size_t column) {
  if (row == 0 || column == 0 || row > g.rows.size()) return nullptr;
  const auto& r = g.rows[row - 1];
  if (column > r.size()) return nullptr;
  return &r[column - 1];
}

// The trimmed text of a cell ("" for a missing cell).
std::string_view text_at(const CellGrid& g, std::size_t row, std::size_t column) {
  const Cell* c = cell_at(g, row, column);
  return c ? trim(c->text) : std::string_view{};
}

bool is_empty_cell(const Cell* c) { return !c || c->kind == CellKind::empty || trim(c->text).empty(); }

std::string cell_name(const CellGrid& g, std::size_t row, std::size_t column) {
  if (g.naming == CellNaming::spreadsheet) return "cell " + column_letters(column) + std::to_string(row);
  return "line " + std::to_string(row) + ", field " + std::to_string(column);
}

std::string row_name(const CellGrid& g, std::size_t row) {
  return (g.naming == CellNaming::spreadsheet ? "row " : "line ") + std::to_string(row);
}

std::string where(const CellGrid& g, std::size_t row, std::size_t column, std::string_view header) {
  return cell_name(g, row, column) + " (column " + quote(header) + ")";
}

BreathTable& fail(BreathTable& t, BreathTableStatus s, std::size_t row, std::size_t column, std::string message) {
  t.status = s;
  t.row = row;
  t.column = column;
  t.message = std::move(message);
  t.breaths.clear();
  t.rows.clear();
  return t;
}

// ---------------------------------------------------------------------------------------
// The header row.

// The column (> t_column) of row `row` whose header is `key`, or 0.
std::size_t find_header(const CellGrid& g, std::size_t row, std::size_t t_column, std::string_view key) {
  const auto& r = g.rows[row - 1];
  for (std::size_t c = t_column + 1; c <= r.size(); ++c)
    if (r[c - 1].kind == CellKind::text && header_key(r[c - 1].text) == key) return c;
  return 0;
}

struct HeaderSearch {
  std::size_t row = 0, column = 0;  // the header found (0: none)
  AnalyserFormat format = AnalyserFormat::automatic;
  std::size_t t_row = 0, t_column = 0;                      // the first `t` cell seen, with or without VO2
  AnalyserFormat other_format = AnalyserFormat::automatic;  // a VO2 of the other format beside it
};

HeaderSearch find_header_row(const CellGrid& g, AnalyserFormat wanted) {
  HeaderSearch h;
  for (std::size_t r = 1; r <= g.rows.size(); ++r) {
    const auto& row = g.rows[r - 1];
    for (std::size_t c = 1; c <= row.size(); ++c) {
      if (row[c - 1].kind != CellKind::text || trim(row[c - 1].text) != kTimeHeader) continue;
      if (h.t_row == 0) {
        h.t_row = r;
        h.t_column = c;
      }
      for (const FormatSpec& f : kFormats) {
        if (find_header(g, r, c, f.vo2_header()) == 0) continue;
        if (wanted == AnalyserFormat::automatic || wanted == f.format) {
          h.row = r;
          h.column = c;
          h.format = f.format;
          return h;
        }
        if (h.other_format == AnalyserFormat::automatic) {
          h.other_format = f.format;
          h.t_row = r;
          h.t_column = c;
        }
      }
    }
  }
  return h;
}

// ---------------------------------------------------------------------------------------
// Units.

enum class TimeUnit { none, clock, seconds, minutes };

std::optional<TimeUnit> time_unit(std::string_view u) {
  u = trim(u);
  if (u.empty() || u == "---") return TimeUnit::none;
  if (u.find(':') != std::string_view::npos) return TimeUnit::clock;  // "hh:mm:ss", "hh:mm:ss.z"
  for (std::string_view s : {"s", "sec", "secs", "second", "seconds"})
    if (equal_nocase(u, s)) return TimeUnit::seconds;
  for (std::string_view m : {"min", "mins", "minute", "minutes"})
    if (equal_nocase(u, m)) return TimeUnit::minutes;
  return std::nullopt;
}

std::string unit_list(BreathQuantity q) {
  std::string s;
  for (const Unit& u : accepted_units(q)) s += (s.empty() ? "" : ", ") + std::string(u.text);
  return s;
}

// The exponent shift of unit `u` for quantity q (the format's default for none).
std::optional<int> unit_shift(std::string_view u, const ColumnSpec& spec) {
  u = trim(u);
  if (u.empty() || u == "---") return spec.default_shift;
  for (const Unit& a : accepted_units(spec.quantity))
    if (equal_nocase(u, a.text)) return a.exponent_shift;
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------
// Times.

struct TimeValue {
  BreathTableStatus status = BreathTableStatus::ok;
  double t_s = 0.0;
  std::string reason;  // when not ok
};

TimeValue day_fraction_to_seconds(double days) {
  // Whole milliseconds, then one division: the double nearest to the millisecond time.
  const double t_s = std::round(days * kSecondsPerDay * kMillisecondsPerSecond) / kMillisecondsPerSecond;
  if (!std::isfinite(t_s)) return {BreathTableStatus::not_finite, 0.0, "out of range as a time of day"};
  return {BreathTableStatus::ok, t_s, {}};
}

TimeValue parse_time_cell(const Cell& c, TimeUnit unit) {
  const std::string_view s = trim(c.text);
  if (c.kind == CellKind::text && s.find(':') != std::string_view::npos) {
    if (const auto t = parse_clock_time(s)) return {BreathTableStatus::ok, *t, {}};
    return {BreathTableStatus::bad_time, 0.0, quote(s) + " is not a time (h:mm:ss or m:ss, optional fraction)"};
  }
  const Decimal v = parse_decimal(s);
  if (v.status == DecimalStatus::not_finite)
    return {BreathTableStatus::not_finite, 0.0, quote(s) + " is not a finite number"};
  if (v.status != DecimalStatus::ok)
    return {BreathTableStatus::bad_time, 0.0, quote(s) + " is not a time (h:mm:ss, m:ss, a day fraction or seconds)"};
  if (c.kind == CellKind::date_time || unit == TimeUnit::clock) return day_fraction_to_seconds(v.value);
  if (unit == TimeUnit::minutes) return {BreathTableStatus::ok, v.value * 60.0, {}};
  return {BreathTableStatus::ok, v.value, {}};
}

}  // namespace

// ---------------------------------------------------------------------------------------

std::string column_letters(std::size_t column) {
  std::string s;
  while (column > 0) {
    const std::size_t d = (column - 1) % 26;
    s.insert(s.begin(), static_cast<char>('A' + d));
    column = (column - 1) / 26;
  }
  return s;
}

Decimal parse_decimal(std::string_view text, int exponent_shift) {
  std::string s(trim(text));
  if (!s.empty() && s.front() == '+') {
    s.erase(0, 1);
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) return {DecimalStatus::not_numeric, 0.0};
  }
  if (s.empty()) return {DecimalStatus::not_numeric, 0.0};
  if (const std::size_t comma = s.find(','); comma != std::string::npos) {
    // A decimal comma: one, and no point (a thousands separator is not a decimal one).
    if (s.find('.') != std::string::npos || s.find(',', comma + 1) != std::string::npos)
      return {DecimalStatus::not_numeric, 0.0};
    s[comma] = '.';
  }
  auto parse = [](const std::string& x, double& v) {
    const char* end = x.data() + x.size();
    const auto [p, ec] = std::from_chars(x.data(), end, v, std::chars_format::general);
    if (ec == std::errc::result_out_of_range && p == end) return DecimalStatus::not_finite;
    if (ec != std::errc() || p != end) return DecimalStatus::not_numeric;
    return std::isfinite(v) ? DecimalStatus::ok : DecimalStatus::not_finite;  // "nan", "inf"
  };
  double v = 0.0;
  if (const DecimalStatus st = parse(s, v); st != DecimalStatus::ok) return {st, 0.0};
  if (exponent_shift == 0) return {DecimalStatus::ok, v};
  // Shift the decimal exponent of the text, so that the result is the double nearest to
  // the decimal value in the new unit (0.298 l/min is 298 ml/min, not 298.00000000000006).
  long long exponent = 0;
  std::size_t e = s.find_first_of("eE");
  if (e != std::string::npos) {
    std::string_view digits(s.data() + e + 1, s.size() - e - 1);
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    const auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), exponent);
    if (ec != std::errc() || p != digits.data() + digits.size()) return {DecimalStatus::not_numeric, 0.0};
  } else {
    e = s.size();
  }
  const std::string shifted = s.substr(0, e) + "e" + std::to_string(exponent + exponent_shift);
  if (const DecimalStatus st = parse(shifted, v); st != DecimalStatus::ok) return {st, 0.0};
  return {DecimalStatus::ok, v};
}

std::optional<double> parse_clock_time(std::string_view text) {
  const std::string_view s = trim(text);
  std::string_view parts[3];
  std::size_t n = 0, start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == ':') {
      if (n == 3) return std::nullopt;
      parts[n++] = s.substr(start, i - start);
      start = i + 1;
    }
  }
  if (n < 2) return std::nullopt;
  // The last part: seconds, with an optional fraction.
  std::string_view seconds = parts[n - 1], fraction;
  if (const std::size_t sep = seconds.find_first_of(".,"); sep != std::string_view::npos) {
    fraction = seconds.substr(sep + 1);
    seconds = seconds.substr(0, sep);
    if (fraction.empty()) return std::nullopt;
  }
  auto digits = [](std::string_view d, std::size_t max_digits, std::uint64_t& v) {
    if (d.empty() || d.size() > max_digits) return false;
    v = 0;
    for (char c : d) {
      if (c < '0' || c > '9') return false;
      v = v * 10 + static_cast<std::uint64_t>(c - '0');
    }
    return true;
  };
  // Hours (or minutes of m:ss) up to 5 digits, minutes and seconds below 60, a fraction
  // to the microsecond: every total below is an integer under 2^53, so the one division
  // at the end rounds correctly (4.8 s is the double nearest to 4.8).
  std::uint64_t lead = 0, minutes = 0, secs = 0, frac = 0;
  if (!digits(parts[0], 5, lead)) return std::nullopt;
  if (n == 3 && (!digits(parts[1], 2, minutes) || minutes >= 60)) return std::nullopt;
  if (!digits(seconds, 2, secs) || secs >= 60) return std::nullopt;
  if (!fraction.empty() && !digits(fraction, 6, frac)) return std::nullopt;
  const std::uint64_t whole = n == 3 ? (lead * 60 + minutes) * 60 + secs : lead * 60 + secs;
  std::uint64_t scale = 1;
  for (std::size_t i = 0; i < fraction.size(); ++i) scale *= 10;
  return static_cast<double>(whole * scale + frac) / static_cast<double>(scale);
}

std::string_view format_name(AnalyserFormat format) {
  switch (format) {
    case AnalyserFormat::cosmed:
      return "COSMED";
    case AnalyserFormat::cortex:
      return "CORTEX";
    case AnalyserFormat::automatic:
      break;
  }
  return "auto";
}

std::optional<AnalyserFormat> parse_analyser_format(std::string_view text) {
  if (text == "cosmed") return AnalyserFormat::cosmed;
  if (text == "cortex") return AnalyserFormat::cortex;
  if (text == "auto") return AnalyserFormat::automatic;
  return std::nullopt;
}


namespace {


}  // namespace


const BreathTableColumn* BreathTable::find(BreathQuantity q) const {
  for (const BreathTableColumn& c : columns)
    if (c.quantity == q) return &c;
  return nullptr;
}

BreathTable read_breath_table(const CellGrid& grid, const BreathTableOptions& options) {
  BreathTable t;
  bool any = false;
  for (const auto& row : grid.rows)
    for (const Cell& c : row) any = any || !is_empty_cell(&c);
  if (!any) return fail(t, BreathTableStatus::empty, 0, 0, "no cells: the sheet or file is empty");

  // The header.
  const HeaderSearch h = find_header_row(grid, options.format);
  if (h.row == 0) {
    if (h.other_format != AnalyserFormat::automatic)
      return fail(t, BreathTableStatus::wrong_format, h.t_row, h.t_column,
                  row_name(grid, h.t_row) + " holds a " + std::string(format_name(h.other_format)) +
                      " breath table (column " + quote(spec_of(h.other_format).vo2_header()) + "), not " +
                      std::string(format_name(options.format)) + " (column " +
                      quote(spec_of(options.format).vo2_header()) + "): use --format auto");
    if (h.t_row != 0) {
      std::string wanted;
      for (const FormatSpec& f : kFormats)
        if (options.format == AnalyserFormat::automatic || options.format == f.format)
          wanted +=
              (wanted.empty() ? "" : " or ") + quote(f.vo2_header()) + " (" + std::string(format_name(f.format)) + ")";
      return fail(t, BreathTableStatus::no_vo2_column, h.t_row, h.t_column,
                  cell_name(grid, h.t_row, h.t_column) + " heads a 't' column, but no " + wanted +
                      " column follows it in " + row_name(grid, h.t_row));
    }
    return fail(t, BreathTableStatus::no_time_column, 0, 0,
                "no breath table: no cell headed 't' (the time column of a COSMED or CORTEX export)");
  }
  t.format = h.format;
  t.naming = grid.naming;
  t.header_row = h.row;
  t.time_column = h.column;
  const auto& header = grid.rows[h.row - 1];
  std::size_t table_end = header.size();
  while (table_end > h.column && is_empty_cell(&header[table_end - 1])) --table_end;

  // Columns read.
  const FormatSpec& spec = spec_of(h.format);
  std::array<const ColumnSpec*, kBreathQuantities> spec_of_column{};
  for (const ColumnSpec& cs : spec) {
    const std::size_t c = find_header(grid, h.row, h.column, cs.header);
    if (c == 0) continue;
    if (const std::size_t again = find_header(grid, h.row, c, cs.header); again != 0)
      return fail(t, BreathTableStatus::duplicate_column, h.row, again,
                  row_name(grid, h.row) + ": column " + quote(cs.header) + " appears twice (" +
                      cell_name(grid, h.row, c) + " and " + cell_name(grid, h.row, again) + ")");
    spec_of_column[t.columns.size()] = &cs;
    t.columns.push_back(BreathTableColumn{cs.quantity, c, std::string(trim(header[c - 1].text)), {}});
  }

  // The units row: its `t` cell is text and not a time, or it is empty and the VO2 cell
  // is text and not a number.
  std::size_t first_data = h.row + 1;
  auto is_label = [&](std::size_t column) {
    const Cell* c = cell_at(grid, h.row + 1, column);
    if (!c || c->kind != CellKind::text) return false;
    const std::string_view s = trim(c->text);
    return !s.empty() && s != "-" && !parse_clock_time(s) && parse_decimal(s).status != DecimalStatus::ok;
  };
  const bool t_empty = is_empty_cell(cell_at(grid, h.row + 1, h.column));
  if (is_label(h.column) || (t_empty && is_label(t.columns.front().column))) {
    t.units_row = h.row + 1;
    first_data = h.row + 2;
  }
  TimeUnit t_unit = TimeUnit::none;
  std::array<int, kBreathQuantities> shift{};
  if (t.units_row != 0) {
    t.time_unit = std::string(text_at(grid, t.units_row, h.column));
    const auto tu = time_unit(t.time_unit);
    if (!tu)
      return fail(t, BreathTableStatus::bad_unit, t.units_row, h.column,
                  where(grid, t.units_row, h.column, kTimeHeader) + ": unit " + quote(t.time_unit) +
                      " is not one physio import converts (a clock format such as hh:mm:ss, s, min)");
    t_unit = *tu;
  }
  for (std::size_t k = 0; k < t.columns.size(); ++k) {
    BreathTableColumn& col = t.columns[k];
    if (t.units_row != 0) col.unit = std::string(text_at(grid, t.units_row, col.column));
    const auto s = unit_shift(col.unit, *spec_of_column[k]);
    if (!s)
      return fail(t, BreathTableStatus::bad_unit, t.units_row, col.column,
                  where(grid, t.units_row, col.column, col.header) + ": unit " + quote(col.unit) +
                      " is not one physio import converts (" + unit_list(col.quantity) + ")");
    shift[k] = *s;
  }

  // Breaths.
  std::size_t prev_row = 0;
  double prev_t = 0.0;
  for (std::size_t r = first_data; r <= grid.rows.size(); ++r) {
    bool blank = true;
    for (std::size_t c = h.column; c <= table_end && blank; ++c) blank = is_empty_cell(cell_at(grid, r, c));
    if (blank) continue;
    const Cell* tc = cell_at(grid, r, h.column);
    if (is_empty_cell(tc))
      return fail(t, BreathTableStatus::bad_time, r, h.column,
                  where(grid, r, h.column, kTimeHeader) + ": empty (every breath needs a time)");
    const TimeValue tv = parse_time_cell(*tc, t_unit);
    if (tv.status != BreathTableStatus::ok)
      return fail(t, tv.status, r, h.column, where(grid, r, h.column, kTimeHeader) + ": " + tv.reason);
    if (prev_row != 0 && tv.t_s < prev_t)
      return fail(t, BreathTableStatus::time_backwards, r, h.column,
                  where(grid, r, h.column, kTimeHeader) + ": time goes backwards (t = " + text::shortest(tv.t_s) +
                      " s after t = " + text::shortest(prev_t) + " s in " + row_name(grid, prev_row) + ")");
    BreathRecord b;
    b.t_s = tv.t_s;
    for (std::size_t k = 0; k < t.columns.size(); ++k) {
      const BreathTableColumn& col = t.columns[k];
      const Cell* vc = cell_at(grid, r, col.column);
      if (is_empty_cell(vc) || trim(vc->text) == "-") continue;  // not measured
      const Decimal v = parse_decimal(vc->text, shift[k]);
      if (v.status == DecimalStatus::not_numeric)
        return fail(t, BreathTableStatus::not_numeric, r, col.column,
                    where(grid, r, col.column, col.header) + ": " + quote(trim(vc->text)) + " is not a number");
      if (v.status == DecimalStatus::not_finite)
        return fail(t, BreathTableStatus::not_finite, r, col.column,
                    where(grid, r, col.column, col.header) + ": " + quote(trim(vc->text)) +
                        " is not a finite number (NaN, infinity and overflow are refused)");
      value(b, col.quantity) = v.value;
    }
    t.breaths.push_back(b);
    t.rows.push_back(r);
    prev_row = r;
    prev_t = tv.t_s;
  }
  if (t.breaths.empty())
    return fail(t, BreathTableStatus::no_breaths, h.row, h.column,
                row_name(grid, h.row) + " holds the " + std::string(format_name(h.format)) +
                    " header, but no breath rows follow");
  return t;
}

// ---------------------------------------------------------------------------------------

const Channel* BreathChannels::find(std::string_view name) const {
  for (const Channel& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

BreathChannels breath_channels(const BreathTable& table, const BreathChannelOptions& options) {
  BreathChannels out;
  if (options.mass_kg && !(std::isfinite(*options.mass_kg) && *options.mass_kg > 0.0)) {
    out.status = BreathChannelStatus::bad_mass;
    out.message = "the body mass must be a positive number of kg";
    return out;
  }
  const auto& breaths = table.breaths;
  if (breaths.empty()) {
    out.status = BreathChannelStatus::no_breaths;
    out.message = "no breaths";
    return out;
  }
  constexpr BreathQuantity kOrder[kBreathQuantities] = {BreathQuantity::vo2_ml_min, BreathQuantity::vco2_ml_min,
                                                        BreathQuantity::hr_bpm,     BreathQuantity::rf_bpm,
                                                        BreathQuantity::vt_l,       BreathQuantity::ve_l_min};
  std::array<Series, kBreathQuantities> series;
  std::size_t hr_zero = 0;
  std::size_t first_merge_row = 0, first_merge_last_row = 0;
  double first_merge_t = 0.0;
  for (std::size_t i = 0; i < breaths.size();) {
    std::size_t j = i + 1;
    while (j < breaths.size() && breaths[j].t_s == breaths[i].t_s) ++j;
    if (j - i > 1) {
      if (out.merged_breaths == 0) {
        first_merge_row = table.rows[i];
        first_merge_last_row = table.rows[j - 1];
        first_merge_t = breaths[i].t_s;
      }
      out.merged_breaths += j - i - 1;
    }
    for (std::size_t k = 0; k < kBreathQuantities; ++k) {
      const BreathQuantity q = kOrder[k];
      double sum = 0.0;
      std::size_t n = 0;
      for (std::size_t m = i; m < j; ++m) {
        const auto& v = value(breaths[m], q);
        if (!v) continue;
        if (q == BreathQuantity::hr_bpm && !(*v > 0.0)) {  // HR 0: no heart-rate signal
          ++hr_zero;
          continue;
        }
        sum += *v;
        ++n;
      }
      if (n == 0) continue;
      series[k].t_s.push_back(breaths[i].t_s);
      series[k].value.push_back(sum / static_cast<double>(n));
    }
    ++out.rows;
    i = j;
  }
  out.t_first_s = breaths.front().t_s;
  out.t_last_s = breaths.back().t_s;

  for (std::size_t k = 0; k < kBreathQuantities; ++k) {
    const BreathQuantity q = kOrder[k];
    const BreathTableColumn* col = table.find(q);
    if (series[k].t_s.empty()) {
      if (!col) continue;
      if (q == BreathQuantity::hr_bpm && hr_zero > 0)
        out.notes.push_back("HR column " + quote(col->header) + " is all zeros (no heart-rate signal): hr_bpm omitted");
      else
        out.notes.push_back("column " + quote(col->header) + " has no values: " + std::string(quantity_name(q)) +
                            " omitted");
      continue;
    }
    if (q == BreathQuantity::hr_bpm && hr_zero > 0)
      out.notes.push_back(std::to_string(hr_zero) + (hr_zero == 1 ? " breath" : " breaths") +
                          " with HR 0 (no signal) left without hr_bpm");
    out.channels.push_back(Channel{std::string(quantity_name(q)), series[k]});
  }
  if (options.mass_kg) {
    for (const auto& [source, name] : {std::pair{BreathQuantity::vo2_ml_min, "vo2_ml_min_kg"},
                                       std::pair{BreathQuantity::vco2_ml_min, "vco2_ml_min_kg"}}) {
      const Series& s = series[static_cast<std::size_t>(source)];
      if (s.t_s.empty()) continue;
      Channel c{name, s};
      for (double& v : c.series.value) v /= *options.mass_kg;
      out.channels.push_back(std::move(c));
    }
  }
  if (out.merged_breaths > 0) {
    const std::string unit = table.naming == CellNaming::spreadsheet ? "rows " : "lines ";
    out.notes.push_back(std::to_string(out.merged_breaths) + " breath" + (out.merged_breaths == 1 ? "" : "s") +
                        " shared a time with the one before (first: " + unit + std::to_string(first_merge_row) +
                        " to " + std::to_string(first_merge_last_row) + " at t = " + text::shortest(first_merge_t) +
                        " s): each group merged into one row, the mean of its values");
  }
  return out;
}

}  // namespace physiod::signal
