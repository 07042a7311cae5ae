// Delimited text -> grid of cells: line splitting, RFC 4180 quotes, delimiter detection
// (see the header for what is accepted and how the delimiter is chosen).
#include "model/signal/delimited_text.h"

#include <vector>

namespace physiod::signal {
namespace {

constexpr std::string_view kBom = "\xEF\xBB\xBF";
constexpr char kCandidates[] = {'\t', ';', ','};
// Lines looked at for the delimiter: CORTEX exports put ~50 lines of metadata above the
// header; far more than that is not a breath table's header any more.
constexpr std::size_t kDetectLines = 1000;

bool is_blank(char c, char delimiter) { return (c == ' ' || c == '\t') && c != delimiter; }

std::string_view trim(std::string_view s, char delimiter) {
  while (!s.empty() && is_blank(s.front(), delimiter)) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back(), delimiter)) s.remove_suffix(1);
  return s;
}

// The lines of the text (CR before LF dropped); a final newline opens no empty line.
std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::size_t end = nl == std::string_view::npos ? text.size() : nl;
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    pos = end + 1;
  }
  return lines;
}

}  // namespace

DelimitedFields split_delimited_line(std::string_view line, char delimiter) {
  DelimitedFields r;
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (true) {
    while (i < n && is_blank(line[i], delimiter)) ++i;
    std::string field;
    if (i < n && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < n) {
        if (line[i] == '"') {
          if (i + 1 < n && line[i + 1] == '"') {
            field += '"';
            i += 2;
          } else {
            ++i;
            closed = true;
            break;
          }
        } else {
          field += line[i++];
        }
      }
      if (!closed) {
        r.unterminated = true;
        return r;
      }
      // Characters after the closing quote up to the delimiter are kept (a number check
      // then refuses them), blanks excepted.
      const std::size_t start = i;
      while (i < n && line[i] != delimiter) ++i;
      field += trim(line.substr(start, i - start), delimiter);
    } else {
      const std::size_t start = i;
      while (i < n && line[i] != delimiter) ++i;
      field = std::string(trim(line.substr(start, i - start), delimiter));
    }
    r.fields.push_back(std::move(field));
    if (i >= n) break;
    ++i;  // the delimiter
  }
  return r;
}

namespace {

bool is_blank_line(std::string_view line) {
  for (char c : line)
    if (c != ' ' && c != '\t') return false;
  return true;
}

std::string_view strip_bom(std::string_view text) {
  if (text.starts_with(kBom)) text.remove_prefix(kBom.size());
  return text;
}

}  // namespace

std::string_view delimiter_name(char delimiter) {
  switch (delimiter) {
    case '\t':
      return "tab";
    case ';':
      return "semicolon";
    case ',':
      return "comma";
    default:
      return "other";
  }
}

char detect_delimiter(std::string_view text) {
  const std::vector<std::string_view> lines = split_lines(strip_bom(text));
  const std::size_t n = lines.size() < kDetectLines ? lines.size() : kDetectLines;
  for (std::size_t i = 0; i < n; ++i) {
    char best = 0;
    std::size_t best_fields = 0;
    for (char d : kCandidates) {
      const DelimitedFields f = split_delimited_line(lines[i], d);
      if (f.unterminated) continue;
      bool has_t = false;
      for (const std::string& x : f.fields) has_t = has_t || x == "t";
      if (has_t && f.fields.size() > best_fields) {
        best = d;
        best_fields = f.fields.size();
      }
    }
    if (best != 0) return best;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (is_blank_line(lines[i])) continue;
    char best = ',';  // on a tie (one field only, say): plain CSV
    const DelimitedFields comma = split_delimited_line(lines[i], ',');
    std::size_t best_fields = comma.unterminated ? 0 : comma.fields.size();
    for (char d : kCandidates) {
      const DelimitedFields f = split_delimited_line(lines[i], d);
      if (!f.unterminated && f.fields.size() > best_fields) {
        best = d;
        best_fields = f.fields.size();
      }
    }
    return best;
  }
  return ',';
}

DelimitedText split_delimited(std::string_view text) { return split_delimited(text, detect_delimiter(text)); }

DelimitedText split_delimited(std::string_view text, char delimiter) {
  DelimitedText out;
  out.delimiter = delimiter;
  out.grid.naming = CellNaming::text;
  const std::vector<std::string_view> lines = split_lines(strip_bom(text));
  bool any = false;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::vector<Cell> row;
    if (!is_blank_line(lines[i])) {
      DelimitedFields f = split_delimited_line(lines[i], delimiter);
      if (f.unterminated) {
        out.status = DelimitedStatus::unterminated_quote;
        out.line = i + 1;
        out.message = "line " + std::to_string(i + 1) + ": a quoted field has no closing quote";
        out.grid.rows.clear();
        return out;
      }
      row.reserve(f.fields.size());
      for (std::string& x : f.fields) {
        const CellKind kind = x.empty() ? CellKind::empty : CellKind::text;
        any = any || kind != CellKind::empty;
        row.push_back(Cell{kind, std::move(x)});
      }
    }
    out.grid.rows.push_back(std::move(row));
  }
  if (!any) {
    out.status = DelimitedStatus::empty;
    out.message = "empty file: no text";
    out.grid.rows.clear();
  }
  return out;
}

}  // namespace physiod::signal
