// Session CSV: parser, 1-s gridding of an input/output pair, formatter (see the header
// for the accepted format and the choices made about equal times).
#include "model/signal/session_csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

#include "model/signal/delimited_text.h"
#include "model/text/utf8.h"
#include "model/text/number_format.h"

namespace physiod::signal {
namespace {

constexpr std::string_view kTimeColumn = "t";
constexpr std::size_t kNotText = static_cast<std::size_t>(-1);
constexpr std::string_view kBom = "\xEF\xBB\xBF";

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

bool is_blank_line(std::string_view s) { return trim(s).empty(); }

enum class NumberStatus { ok, not_numeric, not_finite, out_of_range };

NumberStatus parse_number(std::string_view s, double& v) {
  // std::from_chars takes no leading '+'; accept one, but not "+-1".
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && (s.front() == '-' || s.front() == '+')) return NumberStatus::not_numeric;
  }
  if (s.empty()) return NumberStatus::not_numeric;
  const char* end = s.data() + s.size();
  const auto [p, ec] = std::from_chars(s.data(), end, v, std::chars_format::general);
  if (ec == std::errc::result_out_of_range && p == end) return NumberStatus::out_of_range;
  if (ec != std::errc() || p != end) return NumberStatus::not_numeric;
  if (!std::isfinite(v)) return NumberStatus::not_finite;  // from_chars reads "nan", "inf", "infinity"
  return NumberStatus::ok;
}

std::string quote(std::string_view s) { return text::quoted(s); }

// Line-by-line reader over the text: strips a trailing CR, counts physical lines.
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}
  bool next(std::string_view& line) {
    // A final newline does not open one more (empty) line.
    if (pos_ >= text_.size()) return false;
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    line = text_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  std::size_t number() const { return number_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

SessionCsv& fail(SessionCsv& out, CsvStatus status, std::size_t line, std::string column, std::string message) {
  out.status = status;
  out.line = line;
  out.column = std::move(column);
  out.message = std::move(message);
  out.channels.clear();
  out.rows = 0;
  return out;
}

std::string cell_message(NumberStatus s, const std::string& cell) {
  switch (s) {
    case NumberStatus::not_finite: return quote(cell) + " is not a finite number (NaN and infinity are refused)";
    case NumberStatus::out_of_range: return quote(cell) + " is out of the range of a double";
    default: return quote(cell) + " is not a number";
  }
}

CsvStatus cell_status(NumberStatus s) {
  return s == NumberStatus::not_numeric ? CsvStatus::not_numeric : CsvStatus::not_finite;
}

}  // namespace

bool is_text_column(std::string_view name) {
  return std::find(std::begin(kTextColumns), std::end(kTextColumns), name) != std::end(kTextColumns);
}

const Channel* SessionCsv::find(std::string_view name) const {
  for (const Channel& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

std::string SessionCsv::column_list() const {
  std::string s;
  for (const Channel& c : channels) s += (s.empty() ? "" : ", ") + c.name;
  return s.empty() ? "none" : s;
}

std::vector<std::string> SessionCsv::column_names() const {
  std::vector<std::string> names;
  names.reserve(channels.size());
  for (const Channel& c : channels) names.push_back(c.name);
  return names;
}

SessionCsv parse_session_csv(std::string_view text) {
  SessionCsv out;
  if (text.starts_with(kBom)) text.remove_prefix(kBom.size());
  Lines lines(text);
  std::string_view line;

  // Header: the first non-blank line.
  bool have_header = false;
  while (lines.next(line)) {
    if (!is_blank_line(line)) {
      have_header = true;
      break;
    }
  }
  if (!have_header) return fail(out, CsvStatus::empty, 0, {}, "empty file: no header row");
  const std::size_t header_line = lines.number();
  const DelimitedFields header = split_delimited_line(line, ',');
  if (header.unterminated)
    return fail(out, CsvStatus::unterminated_quote, header_line, {},
                "line " + std::to_string(header_line) + ": a quoted column name has no closing quote");

  std::size_t t_index = header.fields.size();
  std::vector<std::size_t> channel_of(header.fields.size(), 0);  // header column -> channel index
  std::vector<std::size_t> text_of(header.fields.size(), kNotText);  // header column -> text channel
  for (std::size_t k = 0; k < header.fields.size(); ++k) {
    const std::string& name = header.fields[k];
    if (name.empty())
      return fail(out, CsvStatus::bad_header, header_line, {},
                  "line " + std::to_string(header_line) + ": column " + std::to_string(k + 1) + " has no name");
    if (const std::size_t bad = text::first_invalid_utf8(name); bad != std::string::npos)
      return fail(out, CsvStatus::bad_header, header_line, text::escape_for_line(name),
                  "line " + std::to_string(header_line) + ": the name of column " + std::to_string(k + 1) + ", " +
                      quote(name) + ", is not UTF-8 (byte " + std::to_string(bad + 1) +
                      "): a session CSV is UTF-8 text; re-save it as UTF-8");
    for (std::size_t m = 0; m < k; ++m)
      if (header.fields[m] == name)
        return fail(out, CsvStatus::duplicate_column, header_line, name,
                    "line " + std::to_string(header_line) + ": column " + quote(name) + " appears twice (columns " +
                        std::to_string(m + 1) + " and " + std::to_string(k + 1) + ")");
    if (name == kTimeColumn) {
      t_index = k;
    } else if (is_text_column(name)) {
      text_of[k] = out.texts.size();
      out.texts.push_back(TextChannel{name, {}, {}});
    } else {
      channel_of[k] = out.channels.size();
      out.channels.push_back(Channel{name, {}});
    }
  }
  if (t_index == header.fields.size())
    return fail(out, CsvStatus::no_time_column, header_line, std::string(kTimeColumn),
                "line " + std::to_string(header_line) +
                    ": no 't' column (the session CSV needs the time in seconds from session start)");

  std::vector<std::size_t> last_line(out.channels.size(), 0);  // line of each channel's last sample
  double t_prev = 0.0;
  std::size_t t_prev_line = 0;
  while (lines.next(line)) {
    if (is_blank_line(line)) continue;
    const std::size_t ln = lines.number();
    const std::string where = "line " + std::to_string(ln);
    const DelimitedFields row = split_delimited_line(line, ',');
    if (row.unterminated)
      return fail(out, CsvStatus::unterminated_quote, ln, {}, where + ": a quoted cell has no closing quote");
    if (row.fields.size() != header.fields.size())
      return fail(out, CsvStatus::bad_row_length, ln, {},
                  where + ": " + std::to_string(row.fields.size()) + " cells, the header has " +
                      std::to_string(header.fields.size()));

    const std::string& t_cell = row.fields[t_index];
    if (t_cell.empty())
      return fail(out, CsvStatus::empty_time, ln, std::string(kTimeColumn),
                  where + ", column 't': empty (every row needs a time)");
    double t = 0.0;
    if (const NumberStatus s = parse_number(t_cell, t); s != NumberStatus::ok)
      return fail(out, cell_status(s), ln, std::string(kTimeColumn), where + ", column 't': " + cell_message(s, t_cell));
    if (t_prev_line != 0 && t < t_prev)
      return fail(out, CsvStatus::time_backwards, ln, std::string(kTimeColumn),
                  where + ", column 't': time goes backwards (t = " + text::shortest(t) + " s after t = " +
                      text::shortest(t_prev) + " s on line " + std::to_string(t_prev_line) + ")");

    for (std::size_t k = 0; k < row.fields.size(); ++k) {
      if (k == t_index || row.fields[k].empty()) continue;
      if (text_of[k] != kNotText) {
        TextChannel& tc = out.texts[text_of[k]];
        if (!tc.t_s.empty() && tc.t_s.back() == t)
          return fail(out, CsvStatus::duplicate_sample, ln, tc.name,
                      where + ", column " + quote(tc.name) + ": a second value at t = " + text::shortest(t) + " s");
        tc.t_s.push_back(t);
        tc.value.push_back(row.fields[k]);
        continue;
      }
      const std::size_t c = channel_of[k];
      Channel& ch = out.channels[c];
      double v = 0.0;
      if (const NumberStatus s = parse_number(row.fields[k], v); s != NumberStatus::ok)
        return fail(out, cell_status(s), ln, ch.name, where + ", column " + quote(ch.name) + ": " + cell_message(s, row.fields[k]));
      if (!ch.series.t_s.empty() && ch.series.t_s.back() == t)
        return fail(out, CsvStatus::duplicate_sample, ln, ch.name,
                    where + ", column " + quote(ch.name) + ": a second value at t = " + text::shortest(t) +
                        " s (line " + std::to_string(last_line[c]) + " has one)");
      ch.series.t_s.push_back(t);
      ch.series.value.push_back(v);
      last_line[c] = ln;
    }
    if (out.rows == 0) out.t_first_s = t;
    out.t_last_s = t;
    ++out.rows;
    t_prev = t;
    t_prev_line = ln;
  }
  if (out.rows == 0)
    return fail(out, CsvStatus::no_rows, header_line, {}, "line " + std::to_string(header_line) + ": a header and no data rows");
  return out;
}

// ---------------------------------------------------------------------------------------

namespace {

GriddedPair grid_fail(GridStatus s, std::string message) {
  GriddedPair g;
  g.status = s;
  g.message = std::move(message);
  return g;
}

// Points t0, t0 + step, ... up to t_end inclusive. The tolerance keeps a last sample that
// lies on the grid but arrives a rounding error short of it.
std::size_t grid_points(double t0_s, double t_end_s, double step_s) {
  return static_cast<std::size_t>(std::floor((t_end_s - t0_s) / step_s + 1e-9)) + 1;
}

bool resample_into(const Resampled& r, std::string_view what, std::vector<double>& dst, GriddedPair& g) {
  if (r.status != ResampleStatus::ok) {
    g = grid_fail(GridStatus::resample_failed, std::string(what) + ": " + r.message);
    return false;
  }
  dst = r.value;
  return true;
}

}  // namespace

GriddedPair grid_input_output(const Series& input, const Series& output, double step_s) {
  if (!(step_s > 0.0) || !std::isfinite(step_s)) return grid_fail(GridStatus::bad_step, "the grid step must be positive");
  if (input.t_s.empty()) return grid_fail(GridStatus::empty_input, "the input has no samples");
  if (output.t_s.empty()) return grid_fail(GridStatus::empty_output, "the output has no samples");
  const double t0 = std::max(input.t_s.front(), output.t_s.front());
  const double t_end = output.t_s.back();
  if (t_end < t0)
    return grid_fail(GridStatus::no_overlap, "the output's last sample (t = " + text::shortest(t_end) +
                                                 " s) is before the input's first (t = " + text::shortest(t0) + " s)");
  GriddedPair g;
  g.grid = Grid{t0, step_s, grid_points(t0, t_end, step_s)};
  if (!resample_into(hold_previous(input, g.grid), "input", g.input, g)) return g;
  if (!resample_into(interpolate_linear(output, g.grid), "output", g.output, g)) return g;
  return g;
}

GriddedPair grid_input(const Series& input, double t_end_s, double step_s) {
  if (!(step_s > 0.0) || !std::isfinite(step_s)) return grid_fail(GridStatus::bad_step, "the grid step must be positive");
  if (input.t_s.empty()) return grid_fail(GridStatus::empty_input, "the input has no samples");
  const double t0 = input.t_s.front();
  if (!std::isfinite(t_end_s) || t_end_s < t0)
    return grid_fail(GridStatus::no_overlap, "the record ends (t = " + text::shortest(t_end_s) +
                                                 " s) before the input's first sample (t = " + text::shortest(t0) + " s)");
  GriddedPair g;
  g.grid = Grid{t0, step_s, grid_points(t0, t_end_s, step_s)};
  resample_into(hold_previous(input, g.grid), "input", g.input, g);
  return g;
}

// ---------------------------------------------------------------------------------------

namespace {

CsvText text_fail(CsvStatus s, std::string message) {
  CsvText r;
  r.status = s;
  r.message = std::move(message);
  return r;
}

// A name or a text cell as RFC 4180 writes it: quoted when it holds a comma or a quote
// (doubled inside), or begins or ends with a blank (the parser trims unquoted cells).
std::string csv_cell(const std::string& name) {
  const bool needs_quotes = !name.empty() && (name.find_first_of(",\"") != std::string::npos ||
                                              is_blank(name.front()) || is_blank(name.back()));
  if (!needs_quotes) return name;
  std::string q = "\"";
  for (char c : name) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + '"';
}

}  // namespace

CsvText format_session_csv(const std::vector<Channel>& channels) { return format_session_csv(channels, {}); }

CsvText format_session_csv(const std::vector<Channel>& channels, const std::vector<TextChannel>& texts) {
  std::vector<double> times;
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const Channel& ch = channels[c];
    if (ch.name.empty()) return text_fail(CsvStatus::bad_header, "channel " + std::to_string(c + 1) + " has no name");
    if (ch.name == kTimeColumn) return text_fail(CsvStatus::bad_header, "a channel may not be called 't'");
    if (ch.name.find_first_of("\r\n") != std::string::npos)
      return text_fail(CsvStatus::bad_header, "channel " + quote(ch.name) + ": a line break in the name");
    for (std::size_t m = 0; m < c; ++m)
      if (channels[m].name == ch.name) return text_fail(CsvStatus::duplicate_column, "channel " + quote(ch.name) + " appears twice");
    const Series& s = ch.series;
    if (s.t_s.size() != s.value.size())
      return text_fail(CsvStatus::bad_row_length, "channel " + quote(ch.name) + ": times and values differ in length");
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      if (!std::isfinite(s.t_s[i]) || !std::isfinite(s.value[i]))
        return text_fail(CsvStatus::not_finite, "channel " + quote(ch.name) + ": sample " + std::to_string(i) + " is not finite");
      if (i > 0 && !(s.t_s[i] > s.t_s[i - 1]))
        return text_fail(CsvStatus::time_backwards,
                         "channel " + quote(ch.name) + ": time does not increase at sample " + std::to_string(i));
    }
    times.insert(times.end(), s.t_s.begin(), s.t_s.end());
  }
  for (const TextChannel& tc : texts) {
    if (!is_text_column(tc.name)) return text_fail(CsvStatus::bad_header, "column " + quote(tc.name) + " is not a text column");
    for (const Channel& ch : channels)
      if (ch.name == tc.name) return text_fail(CsvStatus::duplicate_column, "channel " + quote(tc.name) + " appears twice");
    if (tc.t_s.size() != tc.value.size())
      return text_fail(CsvStatus::bad_row_length, "column " + quote(tc.name) + ": times and values differ in length");
    for (std::size_t i = 0; i < tc.t_s.size(); ++i) {
      if (!std::isfinite(tc.t_s[i]) || (i > 0 && !(tc.t_s[i] > tc.t_s[i - 1])))
        return text_fail(CsvStatus::time_backwards, "column " + quote(tc.name) + ": time does not increase at sample " + std::to_string(i));
      if (tc.value[i].find_first_of("\r\n") != std::string::npos)
        return text_fail(CsvStatus::bad_row_length, "column " + quote(tc.name) + ": a line break in a cell");
    }
    times.insert(times.end(), tc.t_s.begin(), tc.t_s.end());
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());

  CsvText r;
  r.text = std::string(kTimeColumn);
  for (const Channel& ch : channels) r.text += ',' + csv_cell(ch.name);
  for (const TextChannel& tc : texts) r.text += ',' + csv_cell(tc.name);
  r.text += '\n';
  std::vector<std::size_t> next(channels.size(), 0), next_text(texts.size(), 0);
  for (const double t : times) {
    r.text += text::shortest(t);
    for (std::size_t c = 0; c < channels.size(); ++c) {
      r.text += ',';
      const Series& s = channels[c].series;
      if (next[c] < s.t_s.size() && s.t_s[next[c]] == t) r.text += text::shortest(s.value[next[c]++]);
    }
    for (std::size_t c = 0; c < texts.size(); ++c) {
      r.text += ',';
      const TextChannel& tc = texts[c];
      if (next_text[c] < tc.t_s.size() && tc.t_s[next_text[c]] == t) r.text += csv_cell(tc.value[next_text[c]++]);
    }
    r.text += '\n';
  }
  return r;
}

}  // namespace physiod::signal
