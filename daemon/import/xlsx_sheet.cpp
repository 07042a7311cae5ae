// xlsx -> grid of cells: libzip opens the package, pugixml parses each part; this file
// follows the relationships and maps SpreadsheetML cells (see the header for the parts,
// the sections of ECMA-376 they follow, and the limits).
#include "daemon/import/xlsx_sheet.h"

#include <zip.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <pugixml.hpp>
#include <vector>

namespace physiod::daemon {
namespace {

using signal::Cell;
using signal::CellKind;

constexpr std::uint64_t kMaxPartBytes = 256ull << 20;
constexpr std::size_t kMaxRows = 1048576;         // Excel's sheet: rows 1..2^20
constexpr std::size_t kMaxColumns = 16384;        // columns A..XFD
constexpr std::size_t kMaxGridCells = 2'000'000;  // ~80 MB of cells; a 2-h test of 128 columns is 0.5 M

// Relationship types (ECMA-376 Part 1, 15.2 and 12.3; transitional and strict URIs end alike).
constexpr std::string_view kRelOfficeDocument = "/officeDocument";
constexpr std::string_view kRelWorksheet = "/worksheet";
constexpr std::string_view kRelSharedStrings = "/sharedStrings";
constexpr std::string_view kRelStyles = "/styles";

struct Failure {
  XlsxStatus status;
  std::string message;
};

std::string quote(std::string_view s) { return "'" + std::string(s) + "'"; }

// --- zip ------------------------------------------------------------------------------

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};
using Zip = std::unique_ptr<zip_t, ZipCloser>;

struct ZipFileCloser {
  void operator()(zip_file_t* f) const { zip_fclose(f); }
};

// The part's bytes; nullopt with `failure` unset when the package has no such part.
std::optional<std::string> read_part(zip_t* z, const std::string& name, std::optional<Failure>& failure) {
  // Part names compare without regard to ASCII case (ECMA-376 Part 2, 9.1.1.1).
  const zip_int64_t index = zip_name_locate(z, name.c_str(), ZIP_FL_NOCASE);
  if (index < 0) return std::nullopt;
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat_index(z, static_cast<zip_uint64_t>(index), 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE)) {
    failure = Failure{XlsxStatus::bad_part, "part " + quote(name) + ": cannot read its size (" + zip_strerror(z) + ")"};
    return std::nullopt;
  }
  if (st.size > kMaxPartBytes) {
    failure = Failure{XlsxStatus::too_large, "part " + quote(name) + " is " + std::to_string(st.size >> 20) +
                                                 " MiB uncompressed; physio import reads at most " +
                                                 std::to_string(kMaxPartBytes >> 20) + " MiB"};
    return std::nullopt;
  }
  std::unique_ptr<zip_file_t, ZipFileCloser> f(zip_fopen_index(z, static_cast<zip_uint64_t>(index), 0));
  if (!f) {
    failure = Failure{XlsxStatus::bad_part, "part " + quote(name) + ": " + zip_strerror(z)};
    return std::nullopt;
  }
  std::string data(static_cast<std::size_t>(st.size), '\0');
  std::size_t got = 0;
  // Read to the end of the entry: libzip checks the CRC there.
  while (true) {
    char extra;
    char* dst = got < data.size() ? data.data() + got : &extra;
    const zip_uint64_t want = got < data.size() ? data.size() - got : 1;
    const zip_int64_t n = zip_fread(f.get(), dst, want);
    if (n < 0) {
      failure = Failure{XlsxStatus::bad_part, "part " + quote(name) + " is damaged: " + zip_file_strerror(f.get())};
      return std::nullopt;
    }
    if (n == 0) break;
    if (got >= data.size()) {
      failure = Failure{XlsxStatus::bad_part, "part " + quote(name) + " is damaged: it inflates to more than the " +
                                                  std::to_string(data.size()) + " bytes its zip entry declares"};
      return std::nullopt;
    }
    got += static_cast<std::size_t>(n);
  }
  if (got != data.size()) {
    failure =
        Failure{XlsxStatus::bad_part, "part " + quote(name) + " is damaged: it ends after " + std::to_string(got) +
                                          " of the " + std::to_string(data.size()) + " bytes its zip entry declares"};
    return std::nullopt;
  }
  return data;
}

// --- XML helpers ------------------------------------------------------------------------

// SpreadsheetML may be written with any namespace prefix (<x:c> as well as <c>).
std::string_view local_name(const char* qualified) {
  std::string_view n(qualified);
  const std::size_t colon = n.find(':');
  return colon == std::string_view::npos ? n : n.substr(colon + 1);
}

pugi::xml_node child(pugi::xml_node n, std::string_view name) {
  for (pugi::xml_node c : n.children())
    if (c.type() == pugi::node_element && local_name(c.name()) == name) return c;
  return {};
}

// An attribute by local name (r:id is found whatever its prefix is).
pugi::xml_attribute attribute(pugi::xml_node n, std::string_view name) {
  for (pugi::xml_attribute a : n.attributes())
    if (local_name(a.name()) == name) return a;
  return {};
}

// The attribute without a prefix (r="K4", not r:id).
std::string_view plain_attribute(pugi::xml_node n, const char* name) { return n.attribute(name).value(); }

bool parse_xml(pugi::xml_document& doc, std::string& text, const std::string& part, std::string_view root,
               std::optional<Failure>& failure) {
  // parse_ws_pcdata_single keeps a string that is only blanks (<t xml:space="preserve"> </t>).
  const pugi::xml_parse_result r =
      doc.load_buffer_inplace(text.data(), text.size(), pugi::parse_default | pugi::parse_ws_pcdata_single);
  if (!r) {
    failure = Failure{XlsxStatus::bad_part, "part " + quote(part) + " is not well-formed XML (" + r.description() +
                                                " at byte " + std::to_string(r.offset) + ")"};
    return false;
  }
  const pugi::xml_node e = doc.document_element();
  if (local_name(e.name()) != root) {
    failure = Failure{XlsxStatus::bad_part,
                      "part " + quote(part) + " has root element " + quote(e.name()) + ", not " + quote(root)};
    return false;
  }
  return true;
}

// The text of a string item (<si> or <is>): its <t>, or its rich-text runs' <t> joined;
// phonetic runs (<rPh>) are annotations, not text.
std::string string_item_text(pugi::xml_node item) {
  std::string s;
  for (pugi::xml_node c : item.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string_view n = local_name(c.name());
    if (n == "t") {
      s += c.text().get();
    } else if (n == "r") {
      if (pugi::xml_node t = child(c, "t")) s += t.text().get();
    }
  }
  return s;
}

void append_utf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// _xHHHH_ is one UTF-16 code unit (ECMA-376 Part 1, 22.9.2.19 ST_Xstring); a surrogate
// pair is two of them; a lone surrogate becomes U+FFFD.
std::string decode_xstring(std::string_view s) {
  if (s.find("_x") == std::string_view::npos) return std::string(s);
  auto unit_at = [&](std::size_t i) -> std::optional<std::uint32_t> {
    if (i + 7 > s.size() || s[i] != '_' || s[i + 1] != 'x' || s[i + 6] != '_') return std::nullopt;
    std::uint32_t v = 0;
    for (std::size_t k = i + 2; k < i + 6; ++k) {
      const char c = s[k];
      const int d = c >= '0' && c <= '9'   ? c - '0'
                    : c >= 'a' && c <= 'f' ? c - 'a' + 10
                    : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                           : -1;
      if (d < 0) return std::nullopt;
      v = v * 16 + static_cast<std::uint32_t>(d);
    }
    return v;
  };
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto u = unit_at(i);
    if (!u) {
      out += s[i++];
      continue;
    }
    i += 7;
    if (*u >= 0xD800 && *u <= 0xDBFF) {
      if (const auto low = unit_at(i); low && *low >= 0xDC00 && *low <= 0xDFFF) {
        append_utf8(out, 0x10000 + ((*u - 0xD800) << 10) + (*low - 0xDC00));
        i += 7;
        continue;
      }
      append_utf8(out, 0xFFFD);
    } else if (*u >= 0xDC00 && *u <= 0xDFFF) {
      append_utf8(out, 0xFFFD);
    } else {
      append_utf8(out, *u);
    }
  }
  return out;
}

// --- part names and relationships ---------------------------------------------------------

std::string folder_of(const std::string& part) {
  const std::size_t slash = part.rfind('/');
  return slash == std::string::npos ? std::string() : part.substr(0, slash + 1);
}

// A relationship target resolved against the source part's folder (ECMA-376 Part 2, 9.3.5:
// targets are relative references; a leading '/' is the package root).
std::string resolve(const std::string& source_part, std::string_view target) {
  std::string path =
      target.starts_with("/") ? std::string(target.substr(1)) : folder_of(source_part) + std::string(target);
  std::vector<std::string> segments;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t slash = path.find('/', start);
    const std::size_t end = slash == std::string::npos ? path.size() : slash;
    const std::string seg = path.substr(start, end - start);
    if (seg == "..") {
      if (!segments.empty()) segments.pop_back();
    } else if (!seg.empty() && seg != ".") {
      segments.push_back(seg);
    }
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  std::string out;
  for (const std::string& seg : segments) out += (out.empty() ? "" : "/") + seg;
  return out;
}

// The relationships part of a part: a/b.xml -> a/_rels/b.xml.rels.
std::string rels_of(const std::string& part) {
  const std::string folder = folder_of(part);
  return folder + "_rels/" + part.substr(folder.size()) + ".rels";
}

struct Relationship {
  std::string id, type, target;  // target resolved to a part name
};

std::optional<std::vector<Relationship>> read_relationships(zip_t* z, const std::string& source_part,
                                                            std::optional<Failure>& failure) {
  const std::string name = source_part.empty() ? "_rels/.rels" : rels_of(source_part);
  std::optional<std::string> text = read_part(z, name, failure);
  if (!text) return std::nullopt;
  pugi::xml_document doc;
  if (!parse_xml(doc, *text, name, "Relationships", failure)) return std::nullopt;
  std::vector<Relationship> rels;
  for (pugi::xml_node r : doc.document_element().children()) {
    if (r.type() != pugi::node_element || local_name(r.name()) != "Relationship") continue;
    if (std::string_view(plain_attribute(r, "TargetMode")) == "External") continue;
    rels.push_back(Relationship{plain_attribute(r, "Id").data(), plain_attribute(r, "Type").data(),
                                resolve(source_part, plain_attribute(r, "Target"))});
  }
  return rels;
}

const Relationship* find_type(const std::vector<Relationship>& rels, std::string_view type_suffix) {
  for (const Relationship& r : rels)
    if (std::string_view(r.type).ends_with(type_suffix)) return &r;
  return nullptr;
}

// --- styles --------------------------------------------------------------------------------

bool builtin_is_date_time(unsigned id) {
  // ECMA-376 Part 1, 18.8.30: 14-22 dates and times, 45-47 mm:ss, [h]:mm:ss, mmss.0;
  // 27-36 and 50-58 are the East Asian date formats.
  return (id >= 14 && id <= 22) || (id >= 27 && id <= 36) || (id >= 45 && id <= 47) || (id >= 50 && id <= 58);
}

// A custom format code shows a date or time when it has a date/time token outside quoted
// text, escapes, fill/space directives and brackets ([Red], [$-409]); elapsed-time
// brackets [h], [mm], [ss] count.
bool code_is_date_time(std::string_view code) {
  for (std::size_t i = 0; i < code.size(); ++i) {
    const char c = code[i];
    if (c == '"') {
      const std::size_t close = code.find('"', i + 1);
      if (close == std::string_view::npos) return false;
      i = close;
    } else if (c == '\\' || c == '_' || c == '*') {
      ++i;  // the next character is literal
    } else if (c == '[') {
      const std::size_t close = code.find(']', i + 1);
      if (close == std::string_view::npos) return false;
      const std::string_view inside = code.substr(i + 1, close - i - 1);
      if (!inside.empty() && inside.find_first_not_of("hHmMsS") == std::string_view::npos) return true;
      i = close;
    } else {
      switch (c) {
        case 'y':
        case 'Y':
        case 'm':
        case 'M':
        case 'd':
        case 'D':
        case 'h':
        case 'H':
        case 's':
        case 'S':
          return true;
        default:
          break;
      }
    }
  }
  return false;
}

// For each cell format (index of <cellXfs>): whether it shows numbers as dates or times.
std::optional<std::vector<bool>> read_styles(zip_t* z, const std::string& part, std::optional<Failure>& failure) {
  std::optional<std::string> text = read_part(z, part, failure);
  if (!text) {
    if (failure) return std::nullopt;
    return std::vector<bool>{};  // no styles part: every cell has the General format
  }
  pugi::xml_document doc;
  if (!parse_xml(doc, *text, part, "styleSheet", failure)) return std::nullopt;
  const pugi::xml_node root = doc.document_element();
  std::vector<std::pair<unsigned, bool>> custom;  // numFmtId -> is date/time
  for (pugi::xml_node f : child(root, "numFmts").children())
    if (f.type() == pugi::node_element && local_name(f.name()) == "numFmt")
      custom.emplace_back(f.attribute("numFmtId").as_uint(), code_is_date_time(f.attribute("formatCode").value()));
  std::vector<bool> xf_is_date_time;
  for (pugi::xml_node xf : child(root, "cellXfs").children()) {
    if (xf.type() != pugi::node_element || local_name(xf.name()) != "xf") continue;
    const unsigned id = xf.attribute("numFmtId").as_uint();
    bool date_time = builtin_is_date_time(id);
    for (const auto& [cid, dt] : custom)
      if (cid == id) date_time = dt;
    xf_is_date_time.push_back(date_time);
  }
  return xf_is_date_time;
}

// --- shared strings ----------------------------------------------------------------------

std::optional<std::vector<std::string>> read_shared_strings(zip_t* z, const std::string& part,
                                                            std::optional<Failure>& failure) {
  std::optional<std::string> text = read_part(z, part, failure);
  if (!text) {
    if (failure) return std::nullopt;
    return std::vector<std::string>{};  // a relationship to a missing part: no strings
  }
  pugi::xml_document doc;
  if (!parse_xml(doc, *text, part, "sst", failure)) return std::nullopt;
  std::vector<std::string> strings;
  for (pugi::xml_node si : doc.document_element().children())
    if (si.type() == pugi::node_element && local_name(si.name()) == "si")
      strings.push_back(decode_xstring(string_item_text(si)));
  return strings;
}

// --- the worksheet ------------------------------------------------------------------------

// "K4" -> column 11, row 4 (ECMA-376 Part 1, 18.18.62 ST_CellRef); false when malformed.
bool parse_reference(std::string_view ref, std::size_t& column, std::size_t& row) {
  std::size_t i = 0;
  column = 0;
  while (i < ref.size() && ((ref[i] >= 'A' && ref[i] <= 'Z') || (ref[i] >= 'a' && ref[i] <= 'z'))) {
    const char c = ref[i] >= 'a' ? static_cast<char>(ref[i] - 'a' + 'A') : ref[i];
    column = column * 26 + static_cast<std::size_t>(c - 'A' + 1);
    if (column > kMaxColumns) return false;
    ++i;
  }
  if (i == 0 || i == ref.size()) return false;
  row = 0;
  for (; i < ref.size(); ++i) {
    if (ref[i] < '0' || ref[i] > '9') return false;
    row = row * 10 + static_cast<std::size_t>(ref[i] - '0');
    if (row > kMaxRows) return false;
  }
  return row > 0;
}

bool parse_index(std::string_view s, std::size_t max, std::size_t& v) {
  if (s.empty()) return false;
  v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::size_t>(c - '0');
    if (v > max) return false;
  }
  return true;
}

std::optional<Failure> read_cells(const pugi::xml_document& doc, const std::string& part,
                                  const std::vector<std::string>& strings, const std::vector<bool>& xf_is_date_time,
                                  signal::CellGrid& grid) {
  const pugi::xml_node data = child(doc.document_element(), "sheetData");
  if (!data) return Failure{XlsxStatus::bad_part, "part " + quote(part) + " has no <sheetData>"};
  std::size_t cells_in_grid = 0;
  std::size_t row_number = 0;
  for (pugi::xml_node row : data.children()) {
    if (row.type() != pugi::node_element || local_name(row.name()) != "row") continue;
    const std::string_view r_attr = plain_attribute(row, "r");
    if (r_attr.empty()) {
      ++row_number;  // no reference: the row after the previous one
    } else if (!parse_index(r_attr, kMaxRows, row_number) || row_number == 0) {
      return Failure{XlsxStatus::bad_cell, part + ": bad row number " + quote(r_attr)};
    }
    if (row_number > kMaxRows)
      return Failure{XlsxStatus::bad_cell, part + ": more than " + std::to_string(kMaxRows) + " rows"};
    if (grid.rows.size() < row_number) grid.rows.resize(row_number);
    auto& cells = grid.rows[row_number - 1];
    std::size_t column = 0;
    for (pugi::xml_node c : row.children()) {
      if (c.type() != pugi::node_element || local_name(c.name()) != "c") continue;
      const std::string_view ref = plain_attribute(c, "r");
      if (ref.empty()) {
        ++column;
        if (column > kMaxColumns)
          return Failure{XlsxStatus::bad_cell, part + ": row " + std::to_string(row_number) + " has more than " +
                                                   std::to_string(kMaxColumns) + " columns"};
      } else {
        std::size_t ref_row = 0;
        if (!parse_reference(ref, column, ref_row))
          return Failure{XlsxStatus::bad_cell, part + ": bad cell reference " + quote(ref)};
        if (ref_row != row_number)
          return Failure{XlsxStatus::bad_cell,
                         part + ": cell " + quote(ref) + " inside row " + std::to_string(row_number)};
      }
      if (cells.size() < column) {
        cells_in_grid += column - cells.size();
        if (cells_in_grid > kMaxGridCells)
          return Failure{XlsxStatus::too_large, part + ": the sheet spans more than " + std::to_string(kMaxGridCells) +
                                                    " cells (rows x columns)"};
        cells.resize(column);
      }
      Cell& cell = cells[column - 1];
      if (cell.kind != CellKind::empty)
        return Failure{XlsxStatus::bad_cell, part + ": cell " + signal::column_letters(column) +
                                                 std::to_string(row_number) + " appears twice"};

      const std::string_view type = plain_attribute(c, "t");
      const pugi::xml_node v = child(c, "v");
      if (type == "inlineStr") {
        cell = Cell{CellKind::text, decode_xstring(string_item_text(child(c, "is")))};
      } else if (!v) {
        continue;  // no value (a styled empty cell, or a formula without a cached result)
      } else if (type == "s") {
        std::size_t index = 0;
        if (!parse_index(v.text().get(), strings.size(), index) || index >= strings.size())
          return Failure{XlsxStatus::bad_cell, part + ": cell " + signal::column_letters(column) +
                                                   std::to_string(row_number) + " refers to shared string " +
                                                   quote(v.text().get()) + " of " + std::to_string(strings.size())};
        cell = Cell{CellKind::text, strings[index]};
      } else if (type == "str" || type == "e" || type == "d") {
        cell = Cell{CellKind::text, decode_xstring(v.text().get())};
      } else if (type == "b") {
        cell = Cell{CellKind::text, std::string_view(v.text().get()) == "1" ? "TRUE" : "FALSE"};
      } else {  // "n" or absent: a number
        std::size_t style = 0;
        const std::string_view s_attr = plain_attribute(c, "s");
        const bool date_time = !s_attr.empty() && parse_index(s_attr, xf_is_date_time.size(), style) &&
                               style < xf_is_date_time.size() && xf_is_date_time[style];
        cell = Cell{date_time ? CellKind::date_time : CellKind::number, v.text().get()};
      }
      if (cell.text.empty() && cell.kind == CellKind::text) cell.kind = CellKind::empty;
    }
  }
  return std::nullopt;
}

XlsxSheet fail(XlsxStatus s, std::string message) {
  XlsxSheet out;
  out.status = s;
  out.message = std::move(message);
  return out;
}

XlsxSheet fail(const Failure& f) { return fail(f.status, f.message); }

}  // namespace

XlsxSheet read_xlsx_first_sheet(std::string_view bytes) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* source = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
  if (!source) {
    const std::string m = zip_error_strerror(&error);
    zip_error_fini(&error);
    return fail(XlsxStatus::not_zip, "cannot read the zip archive: " + m);
  }
  // No ZIP_CHECKCONS: its extra header checks refuse packages that Excel opens; a damaged
  // entry is still caught when it is read (inflate and CRC errors).
  Zip zip(zip_open_from_source(source, ZIP_RDONLY, &error));
  if (!zip) {
    zip_source_free(source);
    const std::string m = zip_error_strerror(&error);
    zip_error_fini(&error);
    return fail(XlsxStatus::not_zip,
                "not a readable zip archive, so not an xlsx workbook (damaged or truncated?): " + m);
  }
  zip_error_fini(&error);
  zip_t* z = zip.get();

  std::optional<Failure> failure;
  const auto package_rels = read_relationships(z, "", failure);
  if (failure) return fail(*failure);
  if (!package_rels) return fail(XlsxStatus::not_xlsx, "a zip archive, but not an xlsx workbook: no _rels/.rels part");
  const Relationship* office = find_type(*package_rels, kRelOfficeDocument);
  if (!office)
    return fail(XlsxStatus::not_xlsx, "a zip archive, but not an xlsx workbook: no officeDocument relationship");
  const std::string workbook_part = office->target;

  std::optional<std::string> workbook_text = read_part(z, workbook_part, failure);
  if (failure) return fail(*failure);
  if (!workbook_text)
    return fail(XlsxStatus::not_xlsx,
                "a zip archive, but not an xlsx workbook: its main part " + quote(workbook_part) + " is missing");
  pugi::xml_document workbook;
  if (!parse_xml(workbook, *workbook_text, workbook_part, "workbook", failure)) {
    if (failure->message.find("root element") != std::string::npos)
      return fail(XlsxStatus::not_xlsx, "a zip archive, but not an xlsx workbook: " + failure->message);
    return fail(*failure);
  }
  const auto workbook_rels = read_relationships(z, workbook_part, failure);
  if (failure) return fail(*failure);
  if (!workbook_rels)
    return fail(XlsxStatus::not_xlsx, "the workbook has no relationships part " + quote(rels_of(workbook_part)));

  XlsxSheet out;
  for (pugi::xml_node s : child(workbook.document_element(), "sheets").children()) {
    if (s.type() != pugi::node_element || local_name(s.name()) != "sheet") continue;
    const std::string_view id = attribute(s, "id").value();
    for (const Relationship& r : *workbook_rels) {
      if (r.id == id && std::string_view(r.type).ends_with(kRelWorksheet)) {
        out.sheet_name = s.attribute("name").value();
        out.part = r.target;
        break;
      }
    }
    if (!out.part.empty()) break;
  }
  if (out.part.empty()) return fail(XlsxStatus::not_xlsx, "the workbook has no worksheet");

  std::vector<std::string> strings;
  if (const Relationship* r = find_type(*workbook_rels, kRelSharedStrings)) {
    auto s = read_shared_strings(z, r->target, failure);
    if (!s) return fail(*failure);
    strings = std::move(*s);
  }
  std::vector<bool> xf_is_date_time;
  if (const Relationship* r = find_type(*workbook_rels, kRelStyles)) {
    auto x = read_styles(z, r->target, failure);
    if (!x) return fail(*failure);
    xf_is_date_time = std::move(*x);
  }
  std::optional<std::string> sheet_text = read_part(z, out.part, failure);
  if (failure) return fail(*failure);
  if (!sheet_text) return fail(XlsxStatus::not_xlsx, "the worksheet part " + quote(out.part) + " is missing");
  pugi::xml_document sheet;
  if (!parse_xml(sheet, *sheet_text, out.part, "worksheet", failure)) return fail(*failure);
  if (const auto f = read_cells(sheet, out.part, strings, xf_is_date_time, out.grid)) return fail(*f);
  out.grid.naming = signal::CellNaming::spreadsheet;
  return out;
}

}  // namespace physiod::daemon
