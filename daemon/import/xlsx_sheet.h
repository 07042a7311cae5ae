// The first worksheet of an xlsx workbook (Office Open XML, ECMA-376) as a grid of cells
// for the layout reader of model/signal/analyser_table.h. The zip container is read with
// libzip, the XML parts with pugixml; this file only follows the parts:
//   _rels/.rels (the package's officeDocument relationship, ECMA-376 Part 2, 9.3) ->
//   the workbook (xl/workbook.xml: the first <sheet> whose relationship is a worksheet,
//   Part 1, 18.2.19) -> its relationships (xl/_rels/workbook.xml.rels) -> the worksheet,
//   the shared strings (Part 1, 18.4) and the styles (Part 1, 18.8).
// Cells (<c>, Part 1, 18.3.1.4): shared strings (t="s", rich-text runs joined, phonetic
// runs dropped), inline strings (t="inlineStr"), formula strings (t="str"), booleans,
// errors and ISO dates as text; numbers as written in <v>, of kind date_time when the
// cell's number format is a date or time one (built-in ids 14-22, 27-36, 45-47, 50-58,
// or a custom code with y, m, d, h or s outside quotes and brackets, Part 1, 18.8.30-31).
// Escaped characters _xHHHH_ (Part 1, 22.9.2.19) are decoded. Rows and cells are placed
// by their references (r="K4"; when absent, the one after the previous), so missing
// cells are empty cells of the grid.
// Limits (a malformed or hostile file must not exhaust the gateway's memory): one part
// at most 256 MiB uncompressed, the sheet at most 1,048,576 rows x 16,384 columns (Excel's)
// and a grid of at most 2 million cells.
#pragma once

#include <string>
#include <string_view>

#include "model/signal/analyser_table.h"

namespace physiod::daemon {

enum class XlsxStatus {
  ok,
  not_zip,    // not a readable zip archive (damaged, truncated)
  not_xlsx,   // a zip, but not an xlsx workbook (no workbook part, no worksheet)
  bad_part,   // a part that is not well-formed XML or not of its kind, or unreadable
  too_large,  // past the limits above
  bad_cell,   // a cell or row reference that cannot be placed
};

struct XlsxSheet {
  XlsxStatus status = XlsxStatus::ok;
  std::string message;     // one line
  std::string sheet_name;  // the worksheet read
  std::string part;        // its part name, e.g. "xl/worksheets/sheet1.xml"
  signal::CellGrid grid;   // naming CellNaming::spreadsheet
};

// The bytes are the whole .xlsx file.
XlsxSheet read_xlsx_first_sheet(std::string_view bytes);

}  // namespace physiod::daemon
