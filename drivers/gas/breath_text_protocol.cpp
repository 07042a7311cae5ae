// The "breath-csv" protocol: header-named delimited text, one breath per line
// (see breath_text_protocol.h for the stream and its robustness rules).
#include "drivers/gas/breath_text_protocol.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <optional>

#include "drivers/gas/line_framer.h"
#include "model/text/number_format.h"

namespace physiod::drivers::gas {

namespace {

using signal::BreathRecord;

// The channels a column can map to, with the names an analyser export uses for them.
enum class Field { t_s, vo2_ml_min, vco2_ml_min, hr_bpm, rf_bpm, vt_l, ve_l_min, feo2_pct, feco2_pct, rer };
constexpr int kFields = 10;

struct FieldInfo {
  Field field;
  const char* name;                       // our name (BreathRecord member, JSON name)
  std::array<const char*, 3> analyser;    // export names, matched case-insensitively
};

constexpr FieldInfo kFieldInfo[kFields] = {
    {Field::t_s, "t_s", {"t", nullptr, nullptr}},
    {Field::vo2_ml_min, "vo2_ml_min", {"VO2", nullptr, nullptr}},
    {Field::vco2_ml_min, "vco2_ml_min", {"VCO2", nullptr, nullptr}},
    {Field::hr_bpm, "hr_bpm", {"HR", nullptr, nullptr}},
    {Field::rf_bpm, "rf_bpm", {"Rf", nullptr, nullptr}},
    {Field::vt_l, "vt_l", {"VT", nullptr, nullptr}},
    {Field::ve_l_min, "ve_l_min", {"VE", nullptr, nullptr}},
    {Field::feo2_pct, "feo2_pct", {"FeO2", nullptr, nullptr}},
    {Field::feco2_pct, "feco2_pct", {"FeCO2", nullptr, nullptr}},
    {Field::rer, "rer", {"R", "RQ", "RER"}},
};

std::optional<double>& slot(BreathRecord& b, Field f) {
  switch (f) {
    case Field::vo2_ml_min: return b.vo2_ml_min;
    case Field::vco2_ml_min: return b.vco2_ml_min;
    case Field::hr_bpm: return b.hr_bpm;
    case Field::rf_bpm: return b.rf_bpm;
    case Field::vt_l: return b.vt_l;
    case Field::ve_l_min: return b.ve_l_min;
    case Field::feo2_pct: return b.feo2_pct;
    case Field::feco2_pct: return b.feco2_pct;
    case Field::rer:
    case Field::t_s: break;
  }
  return b.rer;
}

bool iequal(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

void split(std::string_view line, char delim, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == delim) {
      out.push_back(trim(line.substr(start, i - start)));
      start = i + 1;
    }
  }
}

// A number, with a decimal comma accepted when the delimiter is not a comma.
std::optional<double> number(std::string_view s, bool decimal_comma) {
  if (s.empty() || s.size() > 64) return std::nullopt;
  char buf[65];
  std::size_t n = 0;
  for (char c : s) buf[n++] = (decimal_comma && c == ',') ? '.' : c;
  const char* first = buf;
  if (*first == '+') ++first;
  double v = 0.0;
  const auto [p, ec] = std::from_chars(first, buf + n, v);
  if (ec != std::errc() || p != buf + n || !std::isfinite(v)) return std::nullopt;
  return v;
}

// t as seconds, h:mm:ss or m:ss (seconds may carry decimals).
std::optional<double> time_s(std::string_view s, bool decimal_comma) {
  if (s.find(':') == std::string_view::npos) return number(s, decimal_comma);
  double total = 0.0;
  int parts = 0;
  while (true) {
    const std::size_t colon = s.find(':');
    const std::string_view part = s.substr(0, colon);
    const bool last = colon == std::string_view::npos;
    const std::optional<double> v = number(part, decimal_comma);
    if (!v || *v < 0 || (!last && *v != std::floor(*v)) || (parts > 0 && *v >= 60.0)) return std::nullopt;
    total = total * 60.0 + *v;
    if (++parts > 3) return std::nullopt;
    if (last) break;
    s = s.substr(colon + 1);
  }
  return parts >= 2 ? std::optional<double>(total) : std::nullopt;
}

struct MapEntry {
  Field field;
  std::string name;  // header name, or empty when positional
  int position = -1; // 0-based, or -1 when named
};

class BreathTextProtocol final : public Protocol {
 public:
  BreathTextProtocol(std::vector<MapEntry> map, std::size_t max_line)
      : framer_(max_line), user_map_(std::move(map)) {
    positional_ = !user_map_.empty() && std::all_of(user_map_.begin(), user_map_.end(),
                                                    [](const MapEntry& e) { return e.position >= 0; });
    if (positional_) {
      columns_.assign(kFields, -1);
      for (const MapEntry& e : user_map_) columns_[static_cast<int>(e.field)] = e.position;
      width_ = 0;  // any number of fields covering the positions
    }
  }

  std::string_view name() const override { return "breath-csv"; }

  void feed(std::span<const std::uint8_t> bytes, std::int64_t received_ns, std::vector<ProtocolEvent>& out) override {
    framer_.feed(bytes, [&](std::string_view line) { on_line(line, received_ns, out); });
  }

  void reset() override { framer_.reset(); }

  ProtocolCounters counters() const override {
    ProtocolCounters c = counters_;
    const LineFramerCounters& f = framer_.counters();
    c.bytes = f.bytes;
    c.garbage_lines = f.garbage_lines;
    c.overlong_lines = f.overlong_lines;
    c.bytes_discarded = f.bytes_discarded;
    return c;
  }

 private:
  void drop(std::string reason, std::vector<ProtocolEvent>& out) {
    ++counters_.dropped_lines;
    ProtocolEvent e;
    e.kind = ProtocolEvent::Kind::dropped;
    e.message = std::move(reason);
    out.push_back(std::move(e));
  }

  // A header: a line whose first field is text, i.e. does not start like a number or a
  // time (an empty first field, or "1:75", is a data line with a bad t).
  static bool looks_like_header(const std::vector<std::string_view>& fields) {
    if (fields.empty() || fields[0].empty()) return false;
    const char c = fields[0].front();
    return !((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.');
  }

  static char delimiter_of(std::string_view line) {
    const auto count = [&](char c) { return std::count(line.begin(), line.end(), c); };
    const long tabs = count('\t'), semis = count(';'), commas = count(',');
    if (tabs >= semis && tabs >= commas && tabs > 0) return '\t';
    if (semis >= commas && semis > 0) return ';';
    return ',';
  }

  void on_header(std::string_view line, std::vector<ProtocolEvent>& out) {
    const char delim = delimiter_of(line);
    split(line, delim, fields_);
    std::vector<int> columns(kFields, -1);
    std::string mapped;
    for (int f = 0; f < kFields; ++f) {
      const FieldInfo& info = kFieldInfo[f];
      const MapEntry* user = nullptr;
      for (const MapEntry& e : user_map_)
        if (static_cast<int>(e.field) == f) user = &e;
      for (std::size_t i = 0; i < fields_.size() && columns[f] < 0; ++i) {
        bool match = false;
        if (user) {
          match = user->position >= 0 ? static_cast<int>(i) == user->position : iequal(fields_[i], user->name);
        } else {
          for (const char* a : info.analyser) match = match || (a && iequal(fields_[i], a));
        }
        if (match) columns[f] = static_cast<int>(i);
      }
      if (columns[f] >= 0) mapped += (mapped.empty() ? "" : ", ") + std::string(info.name) + "=" +
                                     std::string(fields_[static_cast<std::size_t>(columns[f])]);
    }
    if (columns[static_cast<int>(Field::t_s)] < 0) {
      drop("not a header: no 't' column", out);
      return;
    }
    if (columns[static_cast<int>(Field::vo2_ml_min)] < 0 && columns[static_cast<int>(Field::vco2_ml_min)] < 0) {
      drop("header without a VO2 or VCO2 column", out);
      return;
    }
    columns_ = std::move(columns);
    delim_ = delim;
    width_ = fields_.size();
    have_header_ = true;
    ++counters_.headers;
    ProtocolEvent e;
    e.kind = ProtocolEvent::Kind::header;
    e.message = "header (" + std::to_string(width_) + " columns, delimiter " +
                (delim == '\t' ? std::string("tab") : std::string(1, delim)) + "): " + mapped;
    out.push_back(std::move(e));
  }

  void on_line(std::string_view line, std::int64_t received_ns, std::vector<ProtocolEvent>& out) {
    split(line, have_header_ ? delim_ : delimiter_of(line), fields_);
    if (looks_like_header(fields_)) {
      if (positional_) {
        ++counters_.headers;  // recognised and skipped: the map says where the fields are
        return;
      }
      on_header(line, out);
      return;
    }
    if (!have_header_ && !positional_) {
      drop("no header yet", out);
      return;
    }
    if (!positional_ && fields_.size() != width_) {
      drop(std::to_string(fields_.size()) + " fields, the header has " + std::to_string(width_), out);
      return;
    }
    const bool decimal_comma = delim_ != ',';
    BreathRecord b;
    b.received_ns = received_ns;
    for (int f = 0; f < kFields; ++f) {
      const int col = columns_[f];
      if (col < 0) continue;
      if (static_cast<std::size_t>(col) >= fields_.size()) {
        drop(std::string("no field for ") + kFieldInfo[f].name, out);
        return;
      }
      const std::string_view cell = fields_[static_cast<std::size_t>(col)];
      if (static_cast<Field>(f) == Field::t_s) {
        const std::optional<double> t = time_s(cell, decimal_comma);
        if (!t) {
          drop("t '" + std::string(cell.substr(0, 32)) + "' is not a time", out);
          return;
        }
        b.t_s = *t;
        continue;
      }
      if (cell.empty()) continue;  // absent channel
      const std::optional<double> v = number(cell, decimal_comma);
      if (!v) {
        drop(std::string(kFieldInfo[f].name) + " '" + std::string(cell.substr(0, 32)) + "' is not a number", out);
        return;
      }
      slot(b, static_cast<Field>(f)) = *v;
    }
    if (!b.vo2_ml_min && !b.vco2_ml_min) {
      drop("neither VO2 nor VCO2", out);
      return;
    }
    flag(b);
    ++counters_.breaths;
    if (!b.flags.empty()) ++counters_.flagged_breaths;
    ProtocolEvent e;
    e.kind = ProtocolEvent::Kind::breath;
    e.breath = std::move(b);
    out.push_back(std::move(e));
  }

  void flag(BreathRecord& b) {
    if (last_t_s_ && b.t_s < *last_t_s_)
      b.flags.push_back("t_s went backwards (" + text::shortest(b.t_s) + " after " + text::shortest(*last_t_s_) + ")");
    last_t_s_ = b.t_s;
    for (const signal::ChannelRange& r : signal::kBreathRanges) {
      for (int f = 1; f < kFields; ++f) {
        if (std::string_view(kFieldInfo[f].name) != r.name) continue;
        const std::optional<double>& v = slot(b, static_cast<Field>(f));
        if (v && (*v < r.lo || *v > r.hi))
          b.flags.push_back(std::string(r.name) + " " + text::shortest(*v) + " outside " + text::shortest(r.lo) + ".." +
                            text::shortest(r.hi));
      }
    }
  }

  LineFramer framer_;
  std::vector<MapEntry> user_map_;
  bool positional_ = false;
  bool have_header_ = false;
  char delim_ = ',';
  std::size_t width_ = 0;
  std::vector<int> columns_;
  std::vector<std::string_view> fields_;
  std::optional<double> last_t_s_;
  ProtocolCounters counters_;
};

}  // namespace

ProtocolCreated make_breath_text_protocol(const ProtocolOptions& options) {
  std::vector<MapEntry> map;
  std::string_view rest = options.column_map;
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view entry = trim(rest.substr(0, comma));
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    if (entry.empty()) continue;
    const std::size_t eq = entry.find('=');
    if (eq == std::string_view::npos || eq == 0 || eq + 1 == entry.size())
      return {nullptr, "column map entry '" + std::string(entry) + "' is not field=NAME or field=#N"};
    const std::string_view field = trim(entry.substr(0, eq)), target = trim(entry.substr(eq + 1));
    const FieldInfo* info = nullptr;
    for (const FieldInfo& fi : kFieldInfo)
      if (field == fi.name) info = &fi;
    if (!info) {
      std::string known;
      for (const FieldInfo& fi : kFieldInfo) known += (known.empty() ? "" : ", ") + std::string(fi.name);
      return {nullptr, "column map: unknown field '" + std::string(field) + "' (fields: " + known + ")"};
    }
    MapEntry e{info->field, "", -1};
    if (target.front() == '#') {
      int pos = 0;
      const auto [p, ec] = std::from_chars(target.data() + 1, target.data() + target.size(), pos);
      if (ec != std::errc() || p != target.data() + target.size() || pos < 1 || pos > 1000)
        return {nullptr, "column map: '" + std::string(target) + "' is not a position #1..#1000"};
      e.position = pos - 1;
    } else {
      e.name = std::string(target);
    }
    for (const MapEntry& other : map)
      if (other.field == e.field) return {nullptr, "column map: '" + std::string(field) + "' mapped twice"};
    map.push_back(std::move(e));
  }
  const bool any_positional = std::any_of(map.begin(), map.end(), [](const MapEntry& e) { return e.position >= 0; });
  const bool all_positional = !map.empty() && std::all_of(map.begin(), map.end(), [](const MapEntry& e) { return e.position >= 0; });
  if (any_positional && !all_positional) return {nullptr, "column map: use names or positions, not both"};
  if (all_positional) {
    const auto has = [&](Field f) {
      return std::any_of(map.begin(), map.end(), [&](const MapEntry& e) { return e.field == f; });
    };
    if (!has(Field::t_s)) return {nullptr, "column map: a positional map needs t_s"};
    if (!has(Field::vo2_ml_min) && !has(Field::vco2_ml_min))
      return {nullptr, "column map: a positional map needs vo2_ml_min or vco2_ml_min"};
  }
  if (options.max_line_bytes < 16) return {nullptr, "max_line_bytes must be at least 16"};
  return {std::make_unique<BreathTextProtocol>(std::move(map), options.max_line_bytes), ""};
}

std::string format_breath_header() { return "t,Rf,VT,VE,VO2,VCO2,HR,FeO2,FeCO2,R"; }

std::string format_breath_line(const signal::BreathRecord& b) {
  std::string s = text::shortest(b.t_s);
  for (const std::optional<double>* v :
       {&b.rf_bpm, &b.vt_l, &b.ve_l_min, &b.vo2_ml_min, &b.vco2_ml_min, &b.hr_bpm, &b.feo2_pct, &b.feco2_pct, &b.rer}) {
    s += ',';
    if (*v) s += text::shortest(**v);
  }
  return s;
}

}  // namespace physiod::drivers::gas
