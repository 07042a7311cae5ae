// The real physio binary: `physio import` of whippr's three workbooks (breath count,
// first and last breath against the sheets' cells), example_cosmed.xlsx against its
// plain-number twin example_cosmed_bxb.csv breath by breath, the same sheet as CSV,
// semicolon CSV and TSV with decimal commas and as crafted workbooks (day fractions,
// inline strings, sparse cells), the options, and every bad input (exit code, one line,
// no output file left behind).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "model/signal/session_csv.h"
#include "tests/support/process.h"
#include "tests/support/temp_dir.h"
#include "tests/support/zip_writer.h"
#include "tests/support/test_data.h"

namespace physiod::test {
namespace {

namespace fs = std::filesystem;

std::string whippr(const std::string& name) { return test_data_path("whippr/" + name).string(); }

RunResult physio(const std::vector<std::string>& args, const std::string& stdin_text = {}) {
  std::vector<std::string> argv{PHYSIO_BIN, "import"};
  argv.insert(argv.end(), args.begin(), args.end());
  return run(argv, stdin_text);
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

signal::SessionCsv parse_output(const std::string& text) {
  signal::SessionCsv csv = signal::parse_session_csv(text);
  EXPECT_EQ(csv.status, signal::CsvStatus::ok) << csv.message;
  return csv;
}

double value_at(const signal::SessionCsv& csv, const std::string& column, std::size_t i) {
  const signal::Channel* c = csv.find(column);
  if (!c || i >= c->series.value.size()) return NAN;
  return c->series.value[i];
}

// ---------------------------------------------------------------------------------------
// whippr's workbooks. Ground truth: the cells of xl/worksheets/sheet1.xml (numbers as
// stored in <v>, times as the shared strings hold them), first and last breath rows.

struct Breath {
  double t_s;
  double vo2_ml_min, vco2_ml_min, hr_bpm, rf_bpm, vt_l, ve_l_min;  // NAN: no column
};

struct Workbook {
  const char* file;
  const char* format;
  std::size_t breaths;  // breath rows of the sheet
  std::size_t rows;     // session CSV rows (breaths sharing a time merged)
  std::vector<std::string> columns;
  Breath first, last;
};

const std::vector<std::string> kAll = {"vo2_ml_min", "vco2_ml_min", "hr_bpm", "rf_bpm", "vt_l", "ve_l_min"};
const std::vector<std::string> kNoHr = {"vo2_ml_min", "vco2_ml_min", "rf_bpm", "vt_l", "ve_l_min"};

const Workbook kWorkbooks[] = {
    // Rows 4 (00:00:02) and 757 (00:36:00); HR (column X) is 0 in every row.
    {"example_cosmed.xlsx",
     "COSMED",
     754,
     754,
     kNoHr,
     {2, 379.96390090194785, 300.86701675292295, NAN, 8.0753701211305522, 1.1889905657764828, 9.6015388891775189},
     {2160, 3037.6069492562601, 2882.4601553909624, NAN, 18.237082066869302, 4.2891506749960921, 78.221592857071585}},
    // Rows 4 (00:00:00) and 393 (00:15:20); rows 379 and 380 are both 00:15:05.
    {"ramp_cosmed.xlsx",
     "COSMED",
     390,
     389,
     kAll,
     {0, 654.29708217999109, 579.41589684629071, 93, 23.255813953488371, 0.80782084529235088, 18.786531285868623},
     {920, 3120.3974838883523, 3357.5375105082185, 191, 49.999999999999993, 2.1701887436741409, 108.50943718370704}},
    // Rows 55 (00:00:04,8) and 846 (00:29:16,0); V'O2 and V'CO2 in l/min (0.29799999999999999
    // is 298 ml/min), HF is the heart rate, AF the breathing frequency.
    {"step_cortex.xlsx",
     "CORTEX",
     792,
     792,
     kAll,
     {4.8, 298, 248, 73, 18.5, 0.72, 13.3},
     {1756, 3041, 3188, 168, 37.299999999999997, 2.92, 109}},
};

void expect_breath(const signal::SessionCsv& csv, std::size_t i, const Breath& b) {
  EXPECT_EQ(csv.find("vo2_ml_min")->series.t_s[i], b.t_s);
  // Exact: the session CSV holds the shortest text that reads back to the double that
  // the sheet's decimal text (shifted to ml/min for CORTEX) is nearest to.
  const std::pair<const char*, double> values[] = {{"vo2_ml_min", b.vo2_ml_min},
                                                   {"vco2_ml_min", b.vco2_ml_min},
                                                   {"hr_bpm", b.hr_bpm},
                                                   {"rf_bpm", b.rf_bpm},
                                                   {"vt_l", b.vt_l},
                                                   {"ve_l_min", b.ve_l_min}};
  for (const auto& [column, expected] : values) {
    SCOPED_TRACE(column);
    if (std::isnan(expected)) {
      EXPECT_EQ(csv.find(column), nullptr);
    } else {
      EXPECT_EQ(value_at(csv, column, i), expected);
    }
  }
}

TEST(PhysioImport, WhipprWorkbooks) {
  TempDir dir;
  for (const Workbook& w : kWorkbooks) {
    SCOPED_TRACE(w.file);
    const fs::path out = dir / (std::string(w.file) + ".csv");
    const RunResult r = physio({whippr(w.file), "-o", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(lines(r.err), 1) << "a one-line summary: " << r.err;
    std::cout << r.err;
    EXPECT_TRUE(r.err.starts_with("physio import: ")) << r.err;
    EXPECT_NE(r.err.find(std::string(w.format) + " (detected)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(std::to_string(w.breaths) + " breaths"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
    const signal::SessionCsv csv = parse_output(read_file(out));
    EXPECT_EQ(csv.column_names(), w.columns);
    EXPECT_EQ(csv.rows, w.rows);
    for (const std::string& c : w.columns)
      EXPECT_EQ(csv.find(c)->series.t_s.size(), w.rows) << c << ": one value per row";
    expect_breath(csv, 0, w.first);
    expect_breath(csv, csv.rows - 1, w.last);
  }
}

TEST(PhysioImport, SummaryNotesHeartRateAndMergedBreaths) {
  TempDir dir;
  const RunResult c = physio({whippr("example_cosmed.xlsx"), "-o", (dir / "c.csv").string()});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.err.find("t 2 s to 2160 s (0:00:02 to 0:36:00)"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("note: HR column 'HR' is all zeros (no heart-rate signal): hr_bpm omitted"), std::string::npos)
      << c.err;

  const RunResult r = physio({whippr("ramp_cosmed.xlsx"), "-o", (dir / "r.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("390 breaths"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("389 rows"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 breath shared a time with the one before (first: rows 379 to 380 at t = 905 s)"),
            std::string::npos)
      << r.err;
  // The merged row is the mean of the two breaths (VO2 of rows 379 and 380).
  const signal::SessionCsv csv = parse_output(read_file(dir / "r.csv"));
  const auto& t = csv.find("vo2_ml_min")->series.t_s;
  const auto at = std::find(t.begin(), t.end(), 905.0);
  ASSERT_NE(at, t.end());
  EXPECT_EQ(value_at(csv, "vo2_ml_min", static_cast<std::size_t>(at - t.begin())),
            (3416.2225580653062 + 3548.2203484767429) / 2);
  EXPECT_EQ(*(at + 1), 906.0);

  const RunResult x = physio({whippr("step_cortex.xlsx"), "-o", (dir / "x.csv").string()});
  ASSERT_EQ(x.exit_code, 0) << x.err;
  EXPECT_NE(x.err.find("header row 53"), std::string::npos) << x.err;
  EXPECT_NE(x.err.find("t 4.8 s to 1756 s (0:00:04.800 to 0:29:16)"), std::string::npos) << x.err;
  EXPECT_EQ(x.err.find("note:"), std::string::npos) << x.err;
}

// ---------------------------------------------------------------------------------------
// example_cosmed.xlsx against example_cosmed_bxb.csv (the same breaths as plain numbers).

struct Bxb {
  std::vector<std::vector<std::string>> rows;  // t_s, Rf, VT, VE, VO2, VCO2 as written
};

Bxb read_bxb() {
  Bxb b;
  std::istringstream in(read_test_data("whippr/example_cosmed_bxb.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,Rf_bpm,VT_l,VE_lmin,VO2_mlmin,VCO2_mlmin");
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> cells;
    std::istringstream l(line);
    for (std::string c; std::getline(l, c, ',');) cells.push_back(c);
    EXPECT_EQ(cells.size(), 6u) << line;
    b.rows.push_back(cells);
  }
  return b;
}

TEST(PhysioImport, ExampleCosmedEqualsItsBreathByBreathCsv) {
  TempDir dir;
  const RunResult r = physio({whippr("example_cosmed.xlsx"), "-o", (dir / "c.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const signal::SessionCsv csv = parse_output(read_file(dir / "c.csv"));
  const Bxb bxb = read_bxb();
  ASSERT_EQ(bxb.rows.size(), 754u);
  ASSERT_EQ(csv.rows, bxb.rows.size());
  // Tolerance: none. Both files write each value as the same 17-significant-digit decimal
  // (the sheet's <v> text and the CSV's cell are identical strings), which identifies one
  // IEEE double, and the session CSV writes the shortest text that reads back to it; the
  // times are whole seconds in both (h:mm:ss and integers). Any difference is an error.
  const char* columns[] = {"rf_bpm", "vt_l", "ve_l_min", "vo2_ml_min", "vco2_ml_min"};
  double worst = 0.0;
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < bxb.rows.size(); ++i) {
    const double t = std::stod(bxb.rows[i][0]);
    if (csv.find("vo2_ml_min")->series.t_s[i] != t) ++mismatches;
    for (std::size_t k = 0; k < 5; ++k) {
      const double expected = std::strtod(bxb.rows[i][k + 1].c_str(), nullptr);
      const double got = value_at(csv, columns[k], i);
      worst = std::max(worst, std::fabs(got - expected) / std::fabs(expected));
      if (got != expected) {
        ++mismatches;
        ADD_FAILURE() << "breath " << i << " (t = " << t << " s), " << columns[k] << ": " << got << " vs " << expected;
      }
    }
  }
  std::cout << "example_cosmed.xlsx vs example_cosmed_bxb.csv: " << bxb.rows.size() << " breaths, " << mismatches
            << " mismatches, largest relative difference " << worst << '\n';
  EXPECT_EQ(mismatches, 0u);
}

// ---------------------------------------------------------------------------------------
// The same sheet as text and as crafted workbooks: the same session CSV.

std::string clock_of(const std::string& t_s) {
  const int t = std::stoi(t_s);
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d:%02d:%02d", t / 3600, t / 60 % 60, t % 60);
  return buf;
}

// The COSMED layout (metadata columns on the left, header, units, a blank row, breaths,
// HR all zeros) with the bxb CSV's values; decimal commas when asked (quoted in a comma
// CSV).
std::string cosmed_text(const Bxb& bxb, char d, bool decimal_comma, const std::string& eol = "\n") {
  auto number = [&](std::string s) {
    if (!decimal_comma) return s;
    std::replace(s.begin(), s.end(), '.', ',');
    return d == ',' ? "\"" + s + "\"" : s;
  };
  std::string text;
  auto row = [&](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) text += (i ? std::string(1, d) : "") + cells[i];
    text += eol;
  };
  row({"ID code:", "", "", "Test number:", "", "Barometric press. (mmHg):", "", "t", "Rf", "VT", "VE", "VO2", "VCO2",
       "HR"});
  row({"Last name:", "", "", "Test date:", "", "Temperature (degrees C):", "", "hh:mm:ss", "b/min", "l", "l/min",
       "ml/min", "ml/min", "bpm"});
  row({"First name:", "", "", "Test time:", "", "Humidity;%"});
  const char* labels[] = {"Sex:", "Age:", "Height (cm):", "Weight (Kg):", "Notes:"};
  for (std::size_t i = 0; i < bxb.rows.size(); ++i) {
    const auto& b = bxb.rows[i];
    row({i < 5 ? labels[i] : "", "", "", "", "", "", "", clock_of(b[0]), number(b[1]), number(b[2]), number(b[3]),
         number(b[4]), number(b[5]), "0"});
  }
  return text;
}

TEST(PhysioImport, TextVariantsGiveTheSameSessionCsv) {
  TempDir dir;
  ASSERT_EQ(physio({whippr("example_cosmed.xlsx"), "-o", (dir / "ref.csv").string()}).exit_code, 0);
  const std::string reference = read_file(dir / "ref.csv");
  const Bxb bxb = read_bxb();
  const struct {
    const char* label;
    std::string text;
    const char* source;
  } variants[] = {
      {"comma CSV, decimal points", cosmed_text(bxb, ',', false), "comma-separated text"},
      {"comma CSV, quoted decimal commas, CRLF", cosmed_text(bxb, ',', true, "\r\n"), "comma-separated text"},
      {"semicolon CSV, decimal commas", cosmed_text(bxb, ';', true), "semicolon-separated text"},
      {"TSV, decimal commas", cosmed_text(bxb, '\t', true), "tab-separated text"},
  };
  for (const auto& v : variants) {
    SCOPED_TRACE(v.label);
    write_file(dir / "in.txt", v.text);
    const RunResult r = physio({(dir / "in.txt").string(), "-o", (dir / "out.csv").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(std::string("COSMED (detected), ") + v.source), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("754 breaths"), std::string::npos) << r.err;
    EXPECT_EQ(read_file(dir / "out.csv"), reference) << "the same session CSV, byte for byte";
  }
  // From stdin to stdout.
  const RunResult s = physio({"-", "-o", "-"}, cosmed_text(bxb, ';', true));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_EQ(s.out, reference);
  EXPECT_NE(s.err.find("-> stdout"), std::string::npos) << s.err;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s)
    out += c == '&' ? "&amp;" : c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '"' ? "&quot;" : std::string(1, c);
  return out;
}

std::string inline_cell(const std::string& ref, const std::string& text) {
  return "<c" + (ref.empty() ? "" : " r=\"" + ref + "\"") + " t=\"inlineStr\"><is><t>" + xml_escape(text) +
         "</t></is></c>";
}

std::string number_cell(const std::string& ref, const std::string& v, int style = 0) {
  return "<c" + (ref.empty() ? "" : " r=\"" + ref + "\"") + (style ? " s=\"" + std::to_string(style) + "\"" : "") +
         "><v>" + v + "</v></c>";
}

std::string styles_xml() {
  // xf 1: built-in 21 (h:mm:ss); xf 2: custom [h]:mm:ss.
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?><styleSheet xmlns=\"" + std::string(kSpreadsheetNs) +
         "\"><numFmts count=\"1\"><numFmt numFmtId=\"164\" formatCode=\"[h]:mm:ss\"/></numFmts>"
         "<cellXfs count=\"3\"><xf numFmtId=\"0\"/><xf numFmtId=\"21\"/><xf numFmtId=\"164\"/></cellXfs></styleSheet>";
}

std::string sheet_xml(const std::string& rows) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?><worksheet xmlns=\"" + std::string(kSpreadsheetNs) +
         "\"><sheetData>" + rows + "</sheetData></worksheet>";
}

// Variant "day fractions": header in shared strings, `t` as numbers formatted h:mm:ss or
// [h]:mm:ss (seconds / 86400 written to 17 digits), no units row, the table from column
// C with a metadata column A, no HR cells at all (sparse rows), every 7th row's cells
// listed without references.
// Variant "inline strings": header and units as inline strings, `t` as text m:ss.
std::string crafted_sheet(const Bxb& bxb, bool day_fractions) {
  const char* names[] = {"t", "Rf", "VT", "VE", "VO2", "VCO2"};
  const char* units[] = {"hh:mm:ss", "b/min", "l", "l/min", "ml/min", "ml/min"};
  const std::string cols = "CDEFGH";
  std::string rows = "<row r=\"1\"><c r=\"A1\" t=\"s\"><v>6</v></c>";
  for (int k = 0; k < 6; ++k)
    rows += day_fractions ? "<c r=\"" + cols.substr(k, 1) + "1\" t=\"s\"><v>" + std::to_string(k) + "</v></c>"
                          : inline_cell(cols.substr(k, 1) + "1", names[k]);
  rows += "</row>";
  std::size_t r = 2;
  if (!day_fractions) {
    rows += "<row r=\"2\">";
    for (int k = 0; k < 6; ++k) rows += inline_cell(cols.substr(k, 1) + "2", units[k]);
    rows += "</row>";
    r = 3;
  }
  for (std::size_t i = 0; i < bxb.rows.size(); ++i, ++r) {
    const auto& b = bxb.rows[i];
    const bool no_refs = i % 7 == 3;
    auto ref = [&](int k) { return no_refs ? std::string() : cols.substr(k, 1) + std::to_string(r); };
    rows += "<row r=\"" + std::to_string(r) + "\">";
    if (no_refs) rows += "<c/><c/>";  // A and B, so that the cells without references land in C..H
    if (day_fractions) {
      char v[32];
      std::snprintf(v, sizeof v, "%.17g", std::stod(b[0]) / 86400.0);
      rows += number_cell(ref(0), v, i % 2 ? 1 : 2);
    } else {
      const int t = std::stoi(b[0]);
      rows += inline_cell(ref(0), std::to_string(t / 60) + ":" + (t % 60 < 10 ? "0" : "") + std::to_string(t % 60));
    }
    for (int k = 1; k < 6; ++k) rows += number_cell(ref(k), b[k]);
    rows += "</row>";
  }
  return sheet_xml(rows);
}

TEST(PhysioImport, CraftedWorkbooksGiveTheSameSessionCsv) {
  TempDir dir;
  ASSERT_EQ(physio({whippr("example_cosmed.xlsx"), "-o", (dir / "ref.csv").string()}).exit_code, 0);
  const std::string reference = read_file(dir / "ref.csv");
  const Bxb bxb = read_bxb();
  const std::string strings =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?><sst xmlns=\"" + std::string(kSpreadsheetNs) +
      "\"><si><t>t</t></si><si><t>Rf</t></si><si><t>VT</t></si><si><t>VE</t></si>"
      "<si><r><t>V</t></r><r><t>O2</t></r></si><si><t>VCO2</t></si><si><t>ID code:</t></si></sst>";
  for (const bool day_fractions : {true, false}) {
    SCOPED_TRACE(day_fractions ? "day fractions" : "inline strings");
    write_xlsx(dir / "w.xlsx", crafted_sheet(bxb, day_fractions), strings, styles_xml());
    const RunResult r = physio({(dir / "w.xlsx").string(), "-o", (dir / "out.csv").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("754 breaths"), std::string::npos) << r.err;
    EXPECT_EQ(read_file(dir / "out.csv"), reference) << "the same session CSV, byte for byte";
  }
}

TEST(PhysioImport, CortexLayoutAsTextAndFormatOptions) {
  TempDir dir;
  // step_cortex.xlsx's first and last breath rows (55 and 846) as a semicolon CSV, with
  // its metadata rows above the header.
  write_file(dir / "cortex.csv",
             "xxxx\nxxxx;;;;\n\n"
             "t;VT;AF;V'E (BTPS);V'max (BTPS);V'O2 (STPD);V'CO2;HF;La\n"
             "hh:mm:ss.z;l;1/min;l/min;l/s;l/min;l/min;1/min;mmol/l\n"
             "00:00:04,8;0,72;18,5;13,3;0,42;0,29799999999999999;0,248;73;-\n"
             "00:29:16,0;2,92;37,299999999999997;109;6,98;3,0409999999999999;3,1880000000000002;168;-\n");
  const RunResult r = physio({(dir / "cortex.csv").string(), "--format", "cortex", "-o", (dir / "out.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("CORTEX, semicolon-separated text, header line 4: 2 breaths"), std::string::npos) << r.err;
  const signal::SessionCsv csv = parse_output(read_file(dir / "out.csv"));
  ASSERT_EQ(csv.rows, 2u);
  expect_breath(csv, 0, kWorkbooks[2].first);
  expect_breath(csv, 1, kWorkbooks[2].last);

  // The wrong --format names the layout found.
  const RunResult wrong = physio({whippr("step_cortex.xlsx"), "--format=cosmed", "-o", (dir / "w.csv").string()});
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.err.find("row 53 holds a CORTEX breath table (column 'V'O2'), not COSMED"), std::string::npos)
      << wrong.err;
  EXPECT_FALSE(fs::exists(dir / "w.csv"));
  const RunResult named =
      physio({whippr("example_cosmed.xlsx"), "--format", "cosmed", "-o", (dir / "n.csv").string()});
  ASSERT_EQ(named.exit_code, 0) << named.err;
  EXPECT_NE(named.err.find(": COSMED, xlsx sheet 'Sheet1'"), std::string::npos) << named.err;
}

TEST(PhysioImport, MassAddsPerKilogramChannels) {
  TempDir dir;
  const RunResult r = physio({whippr("ramp_cosmed.xlsx"), "--mass-kg", "76.5", "-o", (dir / "m.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const signal::SessionCsv csv = parse_output(read_file(dir / "m.csv"));
  std::vector<std::string> columns = kAll;
  columns.push_back("vo2_ml_min_kg");
  columns.push_back("vco2_ml_min_kg");
  EXPECT_EQ(csv.column_names(), columns);
  for (std::size_t i = 0; i < csv.rows; ++i) {
    EXPECT_EQ(value_at(csv, "vo2_ml_min_kg", i), value_at(csv, "vo2_ml_min", i) / 76.5);
    EXPECT_EQ(value_at(csv, "vco2_ml_min_kg", i), value_at(csv, "vco2_ml_min", i) / 76.5);
  }
}

// ---------------------------------------------------------------------------------------
// Bad input.

struct BadCase {
  const char* label;
  std::vector<std::string> args;  // @in is the input written below, @out the output path
  int exit_code;
  const char* message;
};

TEST(PhysioImport, BadInputFailsWithOneLineAndNoOutputFile) {
  TempDir in_dir;
  const std::string real = read_test_data("whippr/example_cosmed.xlsx");
  auto put = [&](const std::string& name, const std::string& bytes) {
    write_file(in_dir / name, bytes);
    return (in_dir / name).string();
  };
  std::string damaged = real;
  for (std::size_t i = 300000; i < 300100; ++i) damaged[i] = 'A';
  write_zip(in_dir / "notes.zip", {{"notes.txt", "not a workbook"}});
  write_xlsx(in_dir / "no_t.xlsx",
             sheet_xml("<row r=\"1\">" + inline_cell("A1", "time") + inline_cell("B1", "VO2") + "</row><row r=\"2\">" +
                       number_cell("A2", "1") + number_cell("B2", "300") + "</row>"));
  write_xlsx(in_dir / "text_cell.xlsx",
             sheet_xml("<row r=\"1\">" + inline_cell("A1", "t") + inline_cell("B1", "VO2") + "</row><row r=\"3\">" +
                       inline_cell("A3", "0:00:02") + number_cell("B3", "300") + "</row><row r=\"5\">" +
                       inline_cell("A5", "0:00:04") + inline_cell("B5", "abc") + "</row>"));
  write_xlsx(in_dir / "bad_xml.xlsx", "<worksheet><sheetData><row>");
  const std::string head = "t,VO2,VCO2\n,ml/min,ml/min\n0:00:02,300,250\n";
  const std::vector<BadCase> cases = {
      {"missing file",
       {(in_dir / "none.xlsx").string(), "-o", "@out"},
       1,
       "none.xlsx: cannot read: No such file or directory"},
      {"a directory", {in_dir.path().string(), "-o", "@out"}, 1, "cannot read: is a directory"},
      {"empty file", {put("empty.xlsx", ""), "-o", "@out"}, 1, "empty.xlsx: empty file (0 bytes)"},
      {"blank text", {put("blank.csv", "\n \n,,\n"), "-o", "@out"}, 1, "empty file"},
      {"truncated xlsx (the real file cut in half)",
       {put("half.xlsx", real.substr(0, real.size() / 2)), "-o", "@out"},
       1,
       "half.xlsx: not a readable zip archive, so not an xlsx workbook (damaged or truncated?)"},
      {"damaged compressed sheet",
       {put("damaged.xlsx", damaged), "-o", "@out"},
       1,
       "part 'xl/worksheets/sheet1.xml' is damaged"},
      {"a zip that is not an xlsx",
       {(in_dir / "notes.zip").string(), "-o", "@out"},
       1,
       "notes.zip: a zip archive, but not an xlsx workbook: no _rels/.rels part"},
      {"malformed sheet XML", {(in_dir / "bad_xml.xlsx").string(), "-o", "@out"}, 1, "is not well-formed XML"},
      {"a legacy .xls",
       {put("old.xls", std::string("\xD0\xCF\x11\xE0\xA1\xB1\x1A\xE1", 8) + "rest"), "-o", "@out"},
       1,
       "a legacy Excel .xls (OLE2) file"},
      {"binary garbage", {put("noise.bin", std::string("\x01\x00\x02\x03", 4)), "-o", "@out"}, 1, "a binary file"},
      {"a sheet without a t column",
       {(in_dir / "no_t.xlsx").string(), "-o", "@out"},
       1,
       "no_t.xlsx: xlsx sheet 'Sheet1': no breath table: no cell headed 't'"},
      {"a non-numeric cell in an xlsx",
       {(in_dir / "text_cell.xlsx").string(), "-o", "@out"},
       1,
       "cell B5 (column 'VO2'): 'abc' is not a number"},
      {"a non-numeric cell in a CSV",
       {put("text.csv", head + "0:00:04,300,n/a\n"), "-o", "@out"},
       1,
       "text.csv: comma-separated text: line 4, field 3 (column 'VCO2'): 'n/a' is not a number"},
      {"time going backwards",
       {put("back.csv", head + "0:00:01,300,250\n"), "-o", "@out"},
       1,
       "line 4, field 1 (column 't'): time goes backwards (t = 1 s after t = 2 s in line 3)"},
      {"an unterminated quote",
       {put("quote.csv", head + "0:00:04,\"300\n"), "-o", "@out"},
       1,
       "line 4: a quoted field has no closing quote"},
      {"a VO2 unit not converted",
       {put("unit.csv", "t,VO2\n,ml/kg/min\n0:01,30\n"), "-o", "@out"},
       1,
       "unit 'ml/kg/min' is not one physio import converts"},
      {"an unwritable output",
       {whippr("example_cosmed.xlsx"), "-o", (in_dir / "no/such/dir/out.csv").string()},
       1,
       "cannot write"},
      {"no FILE", {"-o", "@out"}, 2, "FILE is required"},
      {"no -o", {whippr("example_cosmed.xlsx")}, 2, "-o OUT.csv is required"},
      {"two files",
       {whippr("example_cosmed.xlsx"), whippr("ramp_cosmed.xlsx"), "-o", "@out"},
       2,
       "unexpected argument"},
      {"unknown option",
       {whippr("example_cosmed.xlsx"), "-o", "@out", "--sheet", "2"},
       2,
       "unknown option '--sheet'"},
      {"bad format",
       {whippr("example_cosmed.xlsx"), "--format", "xlsx", "-o", "@out"},
       2,
       "bad value 'xlsx' for --format (want cosmed|cortex|auto)"},
      {"zero mass",
       {whippr("example_cosmed.xlsx"), "--mass-kg", "0", "-o", "@out"},
       2,
       "bad value '0' for --mass-kg"},
      {"negative mass",
       {whippr("example_cosmed.xlsx"), "--mass-kg=-70", "-o", "@out"},
       2,
       "bad value '-70' for --mass-kg"},
      {"mass not a number",
       {whippr("example_cosmed.xlsx"), "--mass-kg", "70kg", "-o", "@out"},
       2,
       "bad value '70kg' for --mass-kg"},
      {"mass NaN",
       {whippr("example_cosmed.xlsx"), "--mass-kg", "nan", "-o", "@out"},
       2,
       "bad value 'nan' for --mass-kg"},
      {"option without value", {whippr("example_cosmed.xlsx"), "-o"}, 2, "option -o needs a value"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.label);
    TempDir out_dir;
    const std::string out = (out_dir / "session.csv").string();
    std::vector<std::string> args;
    for (const std::string& a : c.args) args.push_back(a == "@out" ? out : a);
    const RunResult r = physio(args);
    EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
    EXPECT_EQ(lines(r.err), 1) << "one line on stderr: " << r.err;
    EXPECT_TRUE(r.err.starts_with("physio import: ")) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
    EXPECT_TRUE(files_in(out_dir.path()).empty()) << "no output and no temporary file left behind";
  }
}

TEST(PhysioImport, AFailedImportLeavesAnExistingOutputUntouched) {
  TempDir dir;
  write_file(dir / "session.csv", "t,vo2_ml_min\n1,300\n");
  write_file(dir / "bad.csv", "t,VO2\n0:02,300\n0:01,310\n");
  const RunResult r = physio({(dir / "bad.csv").string(), "-o", (dir / "session.csv").string()});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(read_file(dir / "session.csv"), "t,vo2_ml_min\n1,300\n");
  EXPECT_EQ(files_in(dir.path()), (std::vector<std::string>{"bad.csv", "session.csv"}));
  // A good import replaces it, leaving no temporary file.
  const RunResult ok = physio({whippr("example_cosmed.xlsx"), "-o", (dir / "session.csv").string()});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(read_file(dir / "session.csv").starts_with("t,vo2_ml_min,vco2_ml_min,rf_bpm,vt_l,ve_l_min\n2,"));
  EXPECT_EQ(files_in(dir.path()), (std::vector<std::string>{"bad.csv", "session.csv"}));
}

}  // namespace
}  // namespace physiod::test
