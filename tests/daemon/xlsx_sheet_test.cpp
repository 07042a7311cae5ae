// The xlsx reader (daemon/import/xlsx_sheet.h): cells of every kind from crafted packages
// (shared and inline strings, numbers, date/time formats, sparse rows, references left
// out, prefixed elements), whippr's real workbooks, and damaged or foreign packages.
#include "daemon/import/xlsx_sheet.h"

#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"
#include "tests/support/zip_writer.h"
#include "tests/support/test_data.h"

namespace physiod::daemon {
namespace {

using signal::CellKind;
using test::TempDir;

std::string whippr(const std::string& name) { return test::read_test_data("whippr/" + name); }

std::string sheet(const std::string& rows, const std::string& prefix = "") {
  const std::string p = prefix.empty() ? "" : prefix + ":";
  const std::string ns = prefix.empty() ? "xmlns" : "xmlns:" + prefix;
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?><" + p + "worksheet " + ns + "=\"" + test::kSpreadsheetNs + "\"><" +
         p + "sheetData>" + rows + "</" + p + "sheetData></" + p + "worksheet>";
}

std::string sst(const std::string& items) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?><sst xmlns=\"" + std::string(test::kSpreadsheetNs) + "\">" + items +
         "</sst>";
}

// cellXfs: 0 General, 1 built-in 21 (h:mm:ss), 2 custom 164 [h]:mm:ss, 3 custom 165 0.00,
// 4 custom 166 0.0" h" (an h inside quotes is text, not hours), 5 built-in 14 (a date).
std::string styles() {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?><styleSheet xmlns=\"" + std::string(test::kSpreadsheetNs) +
         "\"><numFmts count=\"3\"><numFmt numFmtId=\"164\" formatCode=\"[h]:mm:ss\"/>"
         "<numFmt numFmtId=\"165\" formatCode=\"0.00\"/><numFmt numFmtId=\"166\" formatCode=\"0.0&quot; h&quot;\"/>"
         "</numFmts><cellXfs count=\"6\"><xf numFmtId=\"0\"/><xf numFmtId=\"21\"/><xf numFmtId=\"164\"/>"
         "<xf numFmtId=\"165\"/><xf numFmtId=\"166\"/><xf numFmtId=\"14\"/></cellXfs></styleSheet>";
}

XlsxSheet read(const TempDir& dir, const std::string& sheet_xml, const std::string& strings = {},
               const std::string& style = {}, const test::ZipEntries& extra = {}) {
  test::write_xlsx(dir / "w.xlsx", sheet_xml, strings, style, extra);
  return read_xlsx_first_sheet(test::read_file(dir / "w.xlsx"));
}

const signal::Cell& at(const XlsxSheet& s, std::size_t row, std::size_t column) {
  static const signal::Cell kEmpty;
  if (row > s.grid.rows.size() || column > s.grid.rows[row - 1].size()) return kEmpty;
  return s.grid.rows[row - 1][column - 1];
}

TEST(XlsxSheet, CellsOfEveryKind) {
  TempDir dir;
  const std::string strings =
      sst("<si><t>t</t></si>"                                                           // 0
          "<si><r><t>V</t></r><r><rPr><b/></rPr><t>O2</t></r><rPh><t>x</t></rPh></si>"  // 1: runs, phonetic dropped
          "<si><t>line_x000D_break _x005F_x</t></si>"                                   // 2: escapes
          "<si><t xml:space=\"preserve\"> </t></si>"                                    // 3: a blank
          "<si><t>caf&#233; &amp; &lt;b&gt;</t></si>");                                 // 4: XML escapes, UTF-8
  const XlsxSheet s = read(dir,
                           sheet("<row r=\"1\"><c r=\"A1\" t=\"s\"><v>0</v></c><c r=\"C1\" t=\"s\"><v>1</v></c>"
                                 "<c r=\"D1\" t=\"inlineStr\"><is><t>inline</t></is></c></row>"
                                 "<row r=\"3\"><c r=\"A3\" s=\"1\"><v>2.3148148148148147E-05</v></c>"
                                 "<c r=\"B3\" s=\"2\"><v>0.5</v></c><c r=\"C3\" s=\"3\"><v>379.96</v></c>"
                                 "<c r=\"D3\" s=\"4\"><v>1.5</v></c><c r=\"E3\" s=\"5\"><v>44000</v></c>"
                                 "<c r=\"F3\"><v>-6.8E-2</v></c><c r=\"G3\" t=\"n\"><v>7</v></c></row>"
                                 "<row><c t=\"b\"><v>1</v></c><c t=\"e\"><v>#N/A</v></c>"
                                 "<c t=\"str\"><f>A1</f><v>formula text</v></c><c><f>1+1</f></c>"
                                 "<c t=\"s\"><v>2</v></c><c t=\"s\"><v>3</v></c><c t=\"s\"><v>4</v></c></row>"
                                 "<row r=\"6\"><c r=\"B6\" s=\"3\"/></row>"),
                           strings, styles());
  ASSERT_EQ(s.status, XlsxStatus::ok) << s.message;
  EXPECT_EQ(s.sheet_name, "Sheet1");
  EXPECT_EQ(s.part, "xl/worksheets/sheet1.xml");
  EXPECT_EQ(s.grid.naming, signal::CellNaming::spreadsheet);
  ASSERT_EQ(s.grid.rows.size(), 6u);
  EXPECT_EQ(at(s, 1, 1).kind, CellKind::text);
  EXPECT_EQ(at(s, 1, 1).text, "t");
  EXPECT_EQ(at(s, 1, 2).kind, CellKind::empty) << "B1 is missing";
  EXPECT_EQ(at(s, 1, 3).text, "VO2");
  EXPECT_EQ(at(s, 1, 4).text, "inline");
  EXPECT_TRUE(s.grid.rows[1].empty()) << "row 2 is missing";
  EXPECT_EQ(at(s, 3, 1).kind, CellKind::date_time);  // h:mm:ss
  EXPECT_EQ(at(s, 3, 1).text, "2.3148148148148147E-05");
  EXPECT_EQ(at(s, 3, 2).kind, CellKind::date_time);  // [h]:mm:ss
  EXPECT_EQ(at(s, 3, 3).kind, CellKind::number);     // 0.00
  EXPECT_EQ(at(s, 3, 3).text, "379.96");
  EXPECT_EQ(at(s, 3, 4).kind, CellKind::number);     // 0.0" h"
  EXPECT_EQ(at(s, 3, 5).kind, CellKind::date_time);  // a date
  EXPECT_EQ(at(s, 3, 6).kind, CellKind::number);     // no style
  EXPECT_EQ(at(s, 3, 6).text, "-6.8E-2");
  EXPECT_EQ(at(s, 3, 7).text, "7");
  // Row 4 has no r: the one after row 3; its cells have no r: A, B, C, ...
  EXPECT_EQ(at(s, 4, 1).text, "TRUE");
  EXPECT_EQ(at(s, 4, 2).text, "#N/A");
  EXPECT_EQ(at(s, 4, 2).kind, CellKind::text);
  EXPECT_EQ(at(s, 4, 3).text, "formula text");
  EXPECT_EQ(at(s, 4, 4).kind, CellKind::empty) << "a formula without a cached value";
  EXPECT_EQ(at(s, 4, 5).text, "line\rbreak _x");
  EXPECT_EQ(at(s, 4, 6).text, " ");
  EXPECT_EQ(at(s, 4, 7).text, "caf\xC3\xA9 & <b>");
  EXPECT_EQ(at(s, 6, 2).kind, CellKind::empty) << "a styled cell without a value";
}

TEST(XlsxSheet, PrefixedElementsAndNoStylesPart) {
  TempDir dir;
  const XlsxSheet s = read(dir, sheet("<x:row r=\"2\"><x:c r=\"B2\" t=\"inlineStr\"><x:is><x:t>t</x:t></x:is></x:c>"
                                      "<x:c r=\"C2\" s=\"1\"><x:v>0.25</x:v></x:c></x:row>",
                                      "x"));
  ASSERT_EQ(s.status, XlsxStatus::ok) << s.message;
  EXPECT_EQ(at(s, 2, 2).text, "t");
  EXPECT_EQ(at(s, 2, 3).kind, CellKind::number) << "without a styles part every format is General";
}

TEST(XlsxSheet, WhipprWorkbooks) {
  const XlsxSheet c = read_xlsx_first_sheet(whippr("example_cosmed.xlsx"));
  ASSERT_EQ(c.status, XlsxStatus::ok) << c.message;
  ASSERT_EQ(c.grid.rows.size(), 757u);  // dimension A1:DX757
  EXPECT_EQ(at(c, 1, 10).text, "t");
  EXPECT_EQ(at(c, 1, 14).text, "VO2");
  EXPECT_EQ(at(c, 2, 10).text, "hh:mm:ss");
  EXPECT_EQ(at(c, 3, 10).kind, CellKind::empty);
  EXPECT_EQ(at(c, 4, 10).text, "00:00:02");
  EXPECT_EQ(at(c, 4, 11).kind, CellKind::number);
  EXPECT_EQ(at(c, 4, 11).text, "8.0753701211305522");
  EXPECT_EQ(at(c, 7, 1).text, "Weight (Kg):");
  EXPECT_EQ(at(c, 757, 128).text, "0");  // DX757

  const XlsxSheet x = read_xlsx_first_sheet(whippr("step_cortex.xlsx"));
  ASSERT_EQ(x.status, XlsxStatus::ok) << x.message;
  ASSERT_EQ(x.grid.rows.size(), 846u);
  EXPECT_EQ(at(x, 53, 1).text, "t");
  EXPECT_EQ(at(x, 53, 10).text, "V'O2 (STPD)");
  EXPECT_EQ(at(x, 54, 1).text, "hh:mm:ss.z");
  EXPECT_EQ(at(x, 55, 1).text, "00:00:04,8");
  EXPECT_EQ(at(x, 55, 10).kind, CellKind::number) << "format 0.000 is not a time";
  EXPECT_EQ(at(x, 55, 10).text, "0.29799999999999999");
  EXPECT_EQ(at(x, 55, 19).text, "-");
}

struct BadCase {
  const char* label;
  std::string bytes;  // the whole file
  XlsxStatus status;
  const char* message;
};

TEST(XlsxSheet, DamagedAndForeignPackages) {
  TempDir dir;
  auto xlsx = [&](const std::string& sheet_xml, const std::string& strings = {}, const test::ZipEntries& extra = {}) {
    test::write_xlsx(dir / "b.xlsx", sheet_xml, strings, {}, extra);
    return test::read_file(dir / "b.xlsx");
  };
  auto zip = [&](const test::ZipEntries& entries) {
    test::write_zip(dir / "b.zip", entries);
    return test::read_file(dir / "b.zip");
  };
  const std::string real = whippr("example_cosmed.xlsx");
  std::string flipped = real;
  for (std::size_t i = 300000; i < 300100; ++i) flipped[i] = 'A';
  const std::string rels_docx =
      "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\"><Relationship Id=\"r\" "
      "Type=\"http://schemas.openxmlformats.org/officeDocument/2006/relationships/officeDocument\" "
      "Target=\"word/document.xml\"/></Relationships>";
  std::string huge;
  for (int r = 1; r <= 200; ++r)
    huge += "<row r=\"" + std::to_string(r) + "\"><c r=\"XFD" + std::to_string(r) + "\"><v>1</v></c></row>";
  const std::vector<BadCase> cases = {
      {"the real file cut in half", real.substr(0, real.size() / 2), XlsxStatus::not_zip, "not a readable zip archive"},
      {"the real file with its sheet's compressed data overwritten", flipped, XlsxStatus::bad_part,
       "part 'xl/worksheets/sheet1.xml' is damaged"},
      {"zip magic and garbage", "PK\x03\x04garbage garbage", XlsxStatus::not_zip, "not a readable zip archive"},
      {"a zip of a text file", zip({{"readme.txt", "hello"}}), XlsxStatus::not_xlsx, "no _rels/.rels"},
      {"a word document", zip({{"_rels/.rels", rels_docx}, {"word/document.xml", "<document/>"}}), XlsxStatus::not_xlsx,
       "'word/document.xml' has root element 'document', not 'workbook'"},
      {"malformed sheet XML", xlsx("<worksheet><sheetData><row><c><v>1</v></row>"), XlsxStatus::bad_part,
       "part 'xl/worksheets/sheet1.xml' is not well-formed XML"},
      {"a sheet without sheetData", xlsx("<worksheet/>"), XlsxStatus::bad_part, "has no <sheetData>"},
      {"shared string out of range",
       xlsx(sheet("<row r=\"1\"><c r=\"A1\" t=\"s\"><v>5</v></c></row>"), sst("<si><t>a</t></si>")),
       XlsxStatus::bad_cell, "cell A1 refers to shared string '5' of 1"},
      {"shared strings part missing", xlsx(sheet("<row r=\"1\"><c r=\"A1\" t=\"s\"><v>0</v></c></row>")),
       XlsxStatus::bad_cell, "refers to shared string '0' of 0"},
      {"bad cell reference", xlsx(sheet("<row r=\"1\"><c r=\"1A\"><v>1</v></c></row>")), XlsxStatus::bad_cell,
       "bad cell reference '1A'"},
      {"column past XFD", xlsx(sheet("<row r=\"1\"><c r=\"XFE1\"><v>1</v></c></row>")), XlsxStatus::bad_cell,
       "bad cell reference 'XFE1'"},
      {"cell in another row", xlsx(sheet("<row r=\"1\"><c r=\"A2\"><v>1</v></c></row>")), XlsxStatus::bad_cell,
       "cell 'A2' inside row 1"},
      {"a cell twice", xlsx(sheet("<row r=\"1\"><c r=\"A1\"><v>1</v></c><c r=\"A1\"><v>2</v></c></row>")),
       XlsxStatus::bad_cell, "cell A1 appears twice"},
      {"row 0", xlsx(sheet("<row r=\"0\"/>")), XlsxStatus::bad_cell, "bad row number '0'"},
      {"a sheet spanning too many cells", xlsx(sheet(huge)), XlsxStatus::too_large, "more than 2000000 cells"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.label);
    const XlsxSheet s = read_xlsx_first_sheet(c.bytes);
    EXPECT_EQ(s.status, c.status) << s.message;
    EXPECT_NE(s.message.find(c.message), std::string::npos) << s.message;
    EXPECT_EQ(s.message.find('\n'), std::string::npos);
    EXPECT_TRUE(s.grid.rows.empty());
  }
}

}  // namespace
}  // namespace physiod::daemon
