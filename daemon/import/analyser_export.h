// A gas analyser's export file (xlsx workbook, or the same sheet saved as CSV with commas
// or semicolons, or as TSV) read into the grid of cells that the layout reader of
// model/signal/analyser_table.h takes. The kind is told by the content, not the name:
// a zip archive ("PK\3\4") is read as xlsx (daemon/import/xlsx_sheet.h), an OLE2
// compound file (a legacy .xls) is refused with a hint, text is split by
// model/signal/delimited_text.h, and anything with NUL bytes is refused as binary.
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>

#include "model/signal/analyser_table.h"

namespace physiod::daemon {

enum class ExportStatus {
  ok,
  unreadable,   // the file cannot be read (missing, a directory, no permission)
  empty,        // no bytes, or text without any field
  unsupported,  // a legacy .xls or other binary
  bad_xlsx,     // a zip that is not a readable xlsx workbook
  bad_text,     // delimited text that cannot be split (an unterminated quote)
};

struct AnalyserExport {
  ExportStatus status = ExportStatus::ok;
  std::string message;  // one line, without the file name
  std::string source;   // what was read: "xlsx sheet 'Sheet1'", "semicolon-separated text"
  signal::CellGrid grid;
};

// The bytes of a whole file.
AnalyserExport parse_analyser_export(std::string_view bytes);

// Reads the file ('-': the stream `in`, binary) and parses it.
AnalyserExport read_analyser_export(const std::string& path, std::istream& in);

}  // namespace physiod::daemon
