// Reading an analyser export: the file's bytes, the kind told by its first bytes, then the
// xlsx reader or the delimited-text splitter (see the header).
#include "daemon/import/analyser_export.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <sstream>

#include "daemon/import/xlsx_sheet.h"
#include "model/signal/delimited_text.h"

namespace physiod::daemon {
namespace {

constexpr std::string_view kZipMagic = "PK\x03\x04";
constexpr std::string_view kEmptyZipMagic = "PK\x05\x06";  // an archive without entries
constexpr std::string_view kOle2Magic = "\xD0\xCF\x11\xE0\xA1\xB1\x1A\xE1";

AnalyserExport fail(ExportStatus s, std::string message) {
  AnalyserExport out;
  out.status = s;
  out.message = std::move(message);
  return out;
}

}  // namespace

AnalyserExport parse_analyser_export(std::string_view bytes) {
  if (bytes.empty()) return fail(ExportStatus::empty, "empty file (0 bytes)");
  if (bytes.starts_with(kZipMagic) || bytes.starts_with(kEmptyZipMagic)) {
    XlsxSheet sheet = read_xlsx_first_sheet(bytes);
    if (sheet.status != XlsxStatus::ok) return fail(ExportStatus::bad_xlsx, sheet.message);
    AnalyserExport out;
    out.source = "xlsx sheet '" + sheet.sheet_name + "'";
    out.grid = std::move(sheet.grid);
    return out;
  }
  if (bytes.starts_with(kOle2Magic))
    return fail(ExportStatus::unsupported,
                "a legacy Excel .xls (OLE2) file: save it as .xlsx or CSV from the analyser's software");
  if (bytes.find('\0') != std::string_view::npos)
    return fail(ExportStatus::unsupported, "a binary file: neither an xlsx workbook nor CSV/TSV text");
  signal::DelimitedText text = signal::split_delimited(bytes);
  if (text.status == signal::DelimitedStatus::empty) return fail(ExportStatus::empty, "empty file: no fields");
  if (text.status != signal::DelimitedStatus::ok) return fail(ExportStatus::bad_text, text.message);
  AnalyserExport out;
  out.source = std::string(signal::delimiter_name(text.delimiter)) + "-separated text";
  out.grid = std::move(text.grid);
  return out;
}

AnalyserExport read_analyser_export(const std::string& path, std::istream& in) {
  std::ostringstream s;
  if (path == "-") {
    s << in.rdbuf();
    return parse_analyser_export(s.str());
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return fail(ExportStatus::unreadable, "cannot read: is a directory");
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail(ExportStatus::unreadable, std::string("cannot read: ") + std::strerror(errno));
  s << f.rdbuf();
  if (f.bad()) return fail(ExportStatus::unreadable, "cannot read: read error");
  return parse_analyser_export(s.str());
}

}  // namespace physiod::daemon
