// Gas-analyser breath tables (pure part of `physio import`): delimited-text splitting and
// delimiter detection, single values (decimal commas, clock times, unit shifts), the
// layout reader on COSMED and CORTEX layouts (table-driven, one label per case, garbage
// included), and breaths -> session CSV channels (HR 0, equal times, body mass).
#include "model/signal/analyser_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "model/signal/delimited_text.h"
#include "model/signal/session_csv.h"

namespace physiod::signal {
namespace {

using Opt = std::optional<double>;
constexpr Opt kNone = std::nullopt;

// ---------------------------------------------------------------------------------------
// Single values.

TEST(AnalyserValues, ClockTimes) {
  const struct {
    const char* text;
    double t_s;
  } good[] = {
      {"00:00:02", 2.0},     {"0:02", 2.0},          {"1:02:03", 3723.0},   {"12:34,5", 754.5},
      {"00:00:04,8", 4.8},   {"00:29:16,0", 1756.0}, {"00:00:01.25", 1.25}, {" 0:35:57 ", 2157.0},
      {"25:00:00", 90000.0}, {"90:05", 5405.0},      {"0:0:7", 7.0},        {"0:00:00.000001", 1e-6},
  };
  for (const auto& g : good) {
    SCOPED_TRACE(g.text);
    const auto t = parse_clock_time(g.text);
    ASSERT_TRUE(t);
    EXPECT_EQ(*t, g.t_s);  // exact: one correctly rounded division
  }
  for (const char* bad : {"", ":", "1:60", "1:2:60", "1:60:00", "a:00", "1::00", "1:00:", "1:00,", "-1:00",
                          "1:00:00:00", "100000:00:00", "1:00.1234567", "1:0a", "12", "1,5", "1:00 AM", "hh:mm:ss"}) {
    SCOPED_TRACE(bad);
    EXPECT_FALSE(parse_clock_time(bad));
  }
}

TEST(AnalyserValues, DecimalsCommasAndUnitShifts) {
  const struct {
    const char* text;
    int shift;
    double value;
  } good[] = {
      {"8,075", 0, 8.075},
      {"8.075", 0, 8.075},
      {"+1.5", 0, 1.5},
      {"-2e3", 0, -2000.0},
      {" 42 ", 0, 42.0},
      {"0.298", 3, 298.0},
      {"0,298", 3, 298.0},
      {"6.8E-2", 3, 68.0},
      {"0,72", -3, 0.00072},
      {"1.5e+2", 3, 150000.0},
      {"0.29799999999999999", 3, 298.0},
      {"5.", 0, 5.0},
  };
  for (const auto& g : good) {
    SCOPED_TRACE(g.text);
    const Decimal v = parse_decimal(g.text, g.shift);
    ASSERT_EQ(v.status, DecimalStatus::ok);
    EXPECT_EQ(v.value, g.value);  // the double nearest to the decimal value: exact
  }
  // Shifting the decimal exponent is not multiplying: 1.005 x 1000 is 1004.9999999999999.
  EXPECT_NE(1.005 * 1000.0, 1005.0);
  EXPECT_EQ(parse_decimal("1.005", 3).value, 1005.0);
  EXPECT_NE(0.72 * 1e-3, 0.00072);
  for (const char* bad : {"", "abc", "1.234,5", "1,2,3", "1 2", "0x10", "+-1", "++1", "1e", "--1", "12abc", ","}) {
    SCOPED_TRACE(bad);
    EXPECT_EQ(parse_decimal(bad).status, DecimalStatus::not_numeric);
    EXPECT_EQ(parse_decimal(bad, 3).status, DecimalStatus::not_numeric);
  }
  for (const char* nonfinite : {"nan", "NaN", "inf", "-infinity", "1e999"}) {
    SCOPED_TRACE(nonfinite);
    EXPECT_EQ(parse_decimal(nonfinite).status, DecimalStatus::not_finite);
    EXPECT_EQ(parse_decimal(nonfinite, 3).status, DecimalStatus::not_finite);
  }
  EXPECT_EQ(parse_decimal("1e307", 3).status, DecimalStatus::not_finite);  // finite, but not in ml/min
}

TEST(AnalyserValues, ColumnLettersAndNames) {
  EXPECT_EQ(column_letters(1), "A");
  EXPECT_EQ(column_letters(10), "J");
  EXPECT_EQ(column_letters(26), "Z");
  EXPECT_EQ(column_letters(27), "AA");
  EXPECT_EQ(column_letters(128), "DX");
  EXPECT_EQ(column_letters(16384), "XFD");
  EXPECT_EQ(parse_analyser_format("cosmed"), AnalyserFormat::cosmed);
  EXPECT_EQ(parse_analyser_format("cortex"), AnalyserFormat::cortex);
  EXPECT_EQ(parse_analyser_format("auto"), AnalyserFormat::automatic);
  EXPECT_FALSE(parse_analyser_format("COSMED"));
  EXPECT_FALSE(parse_analyser_format(""));
}

// ---------------------------------------------------------------------------------------
// Delimited text.

TEST(DelimitedText, DetectsTheDelimiterFromTheTimeHeader) {
  const struct {
    const char* label;
    const char* text;
    char delimiter;
  } cases[] = {
      {"comma CSV", "t,VO2\n0:01,300\n", ','},
      {"semicolon CSV with decimal commas", "t;VO2\n0:01;300,5\n", ';'},
      {"TSV with decimal commas", "t\tVO2\n0:01\t300,5\n", '\t'},
      {"metadata lines above the header", "ID;x\nName;y,z\n\nt;V'O2\n0:01;0,3\n", ';'},
      {"semicolon inside a comma CSV's metadata", "Humidity;%,,t,VO2\n,,0:01,300\n", ','},
      {"no t header: the most fields on the first line", "a;b;c\n1,2\n", ';'},
      {"no t header, one field: comma", "hello\n", ','},
      {"a quoted t", "\"t\",\"VO2\"\n", ','},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.label);
    EXPECT_EQ(detect_delimiter(c.text), c.delimiter);
    EXPECT_EQ(split_delimited(c.text).delimiter, c.delimiter);
  }
}

TEST(DelimitedText, SplitsQuotesBlanksBomCrlfAndKeepsLineNumbers) {
  const DelimitedText d = split_delimited("\xEF\xBB\xBFt;VO2;note\r\n\r\n 0:01 ; \"300,5\" ;\"a;\"\"b\"\"\"\r\n;;\n");
  ASSERT_EQ(d.status, DelimitedStatus::ok) << d.message;
  EXPECT_EQ(d.delimiter, ';');
  EXPECT_EQ(d.grid.naming, CellNaming::text);
  ASSERT_EQ(d.grid.rows.size(), 4u);
  EXPECT_TRUE(d.grid.rows[1].empty()) << "a blank line stays an (empty) row";
  ASSERT_EQ(d.grid.rows[2].size(), 3u);
  EXPECT_EQ(d.grid.rows[2][0].text, "0:01");
  EXPECT_EQ(d.grid.rows[2][1].text, "300,5");
  EXPECT_EQ(d.grid.rows[2][2].text, "a;\"b\"");
  EXPECT_EQ(d.grid.rows[2][2].kind, CellKind::text);
  ASSERT_EQ(d.grid.rows[3].size(), 3u);
  EXPECT_EQ(d.grid.rows[3][0].kind, CellKind::empty);

  // Tabs inside a TSV are delimiters, not blanks.
  const DelimitedText t = split_delimited("t\tVO2\n1\t\t2\n", '\t');
  ASSERT_EQ(t.grid.rows[1].size(), 3u);
  EXPECT_EQ(t.grid.rows[1][1].kind, CellKind::empty);

  const DelimitedText bad = split_delimited("t,VO2\n1,\"300\n");
  EXPECT_EQ(bad.status, DelimitedStatus::unterminated_quote);
  EXPECT_EQ(bad.line, 2u);
  EXPECT_NE(bad.message.find("line 2"), std::string::npos) << bad.message;
  for (const char* empty : {"", "\xEF\xBB\xBF", "\n\n  \n", ",,\n,,\n"}) {
    SCOPED_TRACE(empty);
    EXPECT_EQ(split_delimited(empty).status, DelimitedStatus::empty);
  }
}

// ---------------------------------------------------------------------------------------
// The layout reader, on text.

struct Expected {
  double t_s;
  Opt vo2, vco2, hr, rf, vt, ve;
};

struct GoodCase {
  const char* label;
  std::string text;
  AnalyserFormat format;  // asked for
  AnalyserFormat detected;
  std::size_t header_row;
  std::size_t units_row;
  std::vector<Expected> breaths;
};

// A COSMED export's first breaths as whippr's example_cosmed.xlsx has them (values
// shortened), with its left-hand metadata columns, units row and blank row.
const std::vector<Expected> kCosmedBreaths = {
    {2, 379.96, 300.87, 0, 8.075, 1.189, 9.6015},
    {4, 864.36, 664.81, 0, 23.166, 0.91524, 21.202},
    {8, 1317.4, 1075.4, 0, 15.625, 2.1073, 32.926},
};

std::string cosmed_text(char d, bool decimal_comma) {
  auto n = [&](std::string s) {
    if (decimal_comma)
      for (char& c : s)
        if (c == '.') c = ',';
    return d == ',' && decimal_comma ? "\"" + s + "\"" : s;
  };
  std::string s;
  auto row = [&](std::vector<std::string> cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? std::string(1, d) : "") + cells[i];
    s += "\n";
  };
  row({"ID code:", "", "", "Test number:", "", "t", "Rf", "VT", "VE", "VO2", "VCO2", "VO2/Kg", "HR", "Marker"});
  row({"Last name:", "", "", "Test date:", "", "hh:mm:ss", "b/min", "l", "l/min", "ml/min", "ml/min", "ml/min/Kg",
       "bpm", "---"});
  row({"First name:", "", "", "Test time:", "", "", "", "", "", "", "", "", "", ""});
  row({"Sex:", "", "", "N. of steps:", "", "00:00:02", n("8.075"), n("1.189"), n("9.6015"), n("379.96"), n("300.87"),
       n("4.5779"), "0", ""});
  row({"Age:", "", "", "Duration (hh:mm:ss):", "", "00:00:04", n("23.166"), n("0.91524"), n("21.202"), n("864.36"),
       n("664.81"), n("10.414"), "0", ""});
  row({"Height (cm):", "", "", "BSA (m^2):", "", "00:00:08", n("15.625"), n("2.1073"), n("32.926"), n("1317.4"),
       n("1075.4"), n("15.872"), "0", ""});
  row({"Weight (Kg):", "75"});
  return s;
}

TEST(AnalyserTable, ReadsEveryLayoutVariant) {
  const std::vector<GoodCase> cases = {
      {"COSMED comma CSV: metadata columns, units row, blank row, h:mm:ss", cosmed_text(',', false),
       AnalyserFormat::automatic, AnalyserFormat::cosmed, 1, 2, kCosmedBreaths},
      {"COSMED semicolon CSV with decimal commas", cosmed_text(';', true), AnalyserFormat::automatic,
       AnalyserFormat::cosmed, 1, 2, kCosmedBreaths},
      {"COSMED TSV with decimal commas", cosmed_text('\t', true), AnalyserFormat::cosmed, AnalyserFormat::cosmed, 1, 2,
       kCosmedBreaths},
      {"COSMED comma CSV with quoted decimal commas", cosmed_text(',', true), AnalyserFormat::cosmed,
       AnalyserFormat::cosmed, 1, 2, kCosmedBreaths},
      {"m:ss times, no units row (COSMED units)",
       "t,VO2,VCO2\n0:02,300,250\n1:05,310,260\n61:00,1200,1100\n",
       AnalyserFormat::automatic,
       AnalyserFormat::cosmed,
       1,
       0,
       {{2, 300, 250, kNone, kNone, kNone, kNone},
        {65, 310, 260, kNone, kNone, kNone, kNone},
        {3660, 1200, 1100, kNone, kNone, kNone, kNone}}},
      {"mm:ss,s times in a semicolon CSV",
       "t;VO2\nmm:ss,s;ml/min\n00:02,5;300\n01:05,25;310,5\n",
       AnalyserFormat::automatic,
       AnalyserFormat::cosmed,
       1,
       2,
       {{2.5, 300, kNone, kNone, kNone, kNone, kNone}, {65.25, 310.5, kNone, kNone, kNone, kNone, kNone}}},
      {"CORTEX: metadata rows on top, V'O2 (STPD) in l/min, HF, AF, hh:mm:ss,z",
       "xxxx\nxxxx;;;\n\nt;VT;AF;V'E (BTPS);V'O2 "
       "(STPD);V'CO2;HF;La\nhh:mm:ss.z;l;1/min;l/min;l/min;l/min;1/min;mmol/l\n"
       "00:00:04,8;0,72;18,5;13,3;0,298;0,248;73;-\n00:29:16,0;2,92;37,3;109;3,041;3,188;168;-\n",
       AnalyserFormat::automatic,
       AnalyserFormat::cortex,
       4,
       5,
       {{4.8, 298, 248, 73, 18.5, 0.72, 13.3}, {1756, 3041, 3188, 168, 37.3, 2.92, 109}}},
      {"CORTEX without units row: l/min by default",
       "t,V'O2,V'CO2,HF\n0:05,0.3,0.25,80\n",
       AnalyserFormat::cortex,
       AnalyserFormat::cortex,
       1,
       0,
       {{5, 300, 250, 80, kNone, kNone, kNone}}},
      {"missing cells: short rows, empty cells and '-' are no samples",
       "t,VO2,VCO2,HR,Rf\n,ml/min,ml/min,bpm,b/min\n0:01,300,,90\n0:02,310\n0:03,-,260,-,12\n",
       AnalyserFormat::automatic,
       AnalyserFormat::cosmed,
       1,
       2,
       {{1, 300, kNone, 90, kNone, kNone, kNone},
        {2, 310, kNone, kNone, kNone, kNone, kNone},
        {3, kNone, 260, kNone, 12, kNone, kNone}}},
      {"COSMED with VO2 in l/min and VT in ml",
       "t,VO2,VT\n,l/min,ml\n0:01,1.25,850\n",
       AnalyserFormat::automatic,
       AnalyserFormat::cosmed,
       1,
       2,
       {{1, 1250, kNone, kNone, kNone, 0.85, kNone}}},
      {"t in seconds",
       "t,VO2\ns,ml/min\n2,300\n4.5,310\n",
       AnalyserFormat::automatic,
       AnalyserFormat::cosmed,
       1,
       2,
       {{2, 300, kNone, kNone, kNone, kNone, kNone}, {4.5, 310, kNone, kNone, kNone, kNone, kNone}}},
      {"t in minutes",
       "t,VO2\nmin,ml/min\n0.5,300\n",
       AnalyserFormat::automatic,
       AnalyserFormat::cosmed,
       1,
       2,
       {{30, 300, kNone, kNone, kNone, kNone, kNone}}},
      {"t as day fractions in a clock column",
       "t,VO2\nhh:mm:ss,ml/min\n2.3148148148148147E-05,300\n0.5,310\n",
       AnalyserFormat::automatic,
       AnalyserFormat::cosmed,
       1,
       2,
       {{2, 300, kNone, kNone, kNone, kNone, kNone}, {43200, 310, kNone, kNone, kNone, kNone, kNone}}},
      {"header names with blanks, metadata 't' not followed by VO2 is skipped",
       "t,x\n\n  t  , VO2 ,Rf\n0:01,300,10\n",
       AnalyserFormat::automatic,
       AnalyserFormat::cosmed,
       3,
       0,
       {{1, 300, kNone, kNone, 10, kNone, kNone}}},
      {"equal times are kept (merged later)",
       "t,VO2\n0:05,300\n0:05,320\n",
       AnalyserFormat::automatic,
       AnalyserFormat::cosmed,
       1,
       0,
       {{5, 300, kNone, kNone, kNone, kNone, kNone}, {5, 320, kNone, kNone, kNone, kNone, kNone}}},
  };
  for (const GoodCase& c : cases) {
    SCOPED_TRACE(c.label);
    const DelimitedText d = split_delimited(c.text);
    ASSERT_EQ(d.status, DelimitedStatus::ok) << d.message;
    const BreathTable t = read_breath_table(d.grid, {c.format});
    ASSERT_EQ(t.status, BreathTableStatus::ok) << t.message;
    EXPECT_EQ(t.format, c.detected);
    EXPECT_EQ(t.header_row, c.header_row);
    EXPECT_EQ(t.units_row, c.units_row);
    ASSERT_EQ(t.breaths.size(), c.breaths.size());
    for (std::size_t i = 0; i < c.breaths.size(); ++i) {
      SCOPED_TRACE("breath " + std::to_string(i));
      const BreathRecord& b = t.breaths[i];
      const Expected& e = c.breaths[i];
      // Exact: every value is the double nearest to its decimal text (in the new unit).
      EXPECT_EQ(b.t_s, e.t_s);
      EXPECT_EQ(b.vo2_ml_min, e.vo2);
      EXPECT_EQ(b.vco2_ml_min, e.vco2);
      EXPECT_EQ(b.hr_bpm, e.hr);
      EXPECT_EQ(b.rf_bpm, e.rf);
      EXPECT_EQ(b.vt_l, e.vt);
      EXPECT_EQ(b.ve_l_min, e.ve);
    }
  }
}

struct BadCase {
  const char* label;
  std::string text;
  AnalyserFormat format;
  BreathTableStatus status;
  const char* message;  // a substring
};

TEST(AnalyserTable, RefusesBadTablesNamingTheCell) {
  const std::string head = "t,VO2,VCO2\n,ml/min,ml/min\n0:01,300,250\n";
  const std::vector<BadCase> cases = {
      {"no t column", "time,VO2\n1,300\n", AnalyserFormat::automatic, BreathTableStatus::no_time_column,
       "no cell headed 't'"},
      {"t without VO2", "t,Rf,VT\n0:01,10,1\n", AnalyserFormat::automatic, BreathTableStatus::no_vo2_column,
       "line 1, field 1 heads a 't' column, but no 'VO2' (COSMED) or 'V'O2' (CORTEX) column follows it"},
      {"VO2 left of t does not count", "VO2,t\n300,0:01\n", AnalyserFormat::automatic, BreathTableStatus::no_vo2_column,
       "no 'VO2'"},
      {"COSMED table read as CORTEX", head, AnalyserFormat::cortex, BreathTableStatus::wrong_format,
       "line 1 holds a COSMED breath table (column 'VO2'), not CORTEX (column 'V'O2'): use --format auto"},
      {"CORTEX table read as COSMED", "t,V'O2 (STPD)\n0:01,0.3\n", AnalyserFormat::cosmed,
       BreathTableStatus::wrong_format, "holds a CORTEX breath table"},
      {"non-numeric cell", head + "0:02,abc,260\n", AnalyserFormat::automatic, BreathTableStatus::not_numeric,
       "line 4, field 2 (column 'VO2'): 'abc' is not a number"},
      {"thousands separator", head + "0:02,\"1.234,5\",260\n", AnalyserFormat::automatic,
       BreathTableStatus::not_numeric, "'1.234,5' is not a number"},
      {"NaN", head + "0:02,300,NaN\n", AnalyserFormat::automatic, BreathTableStatus::not_finite,
       "line 4, field 3 (column 'VCO2'): 'NaN' is not a finite number"},
      {"infinity", head + "0:02,inf,250\n", AnalyserFormat::automatic, BreathTableStatus::not_finite, "'inf'"},
      {"time going backwards", head + "0:00,300,250\n", AnalyserFormat::automatic, BreathTableStatus::time_backwards,
       "line 4, field 1 (column 't'): time goes backwards (t = 0 s after t = 1 s in line 3)"},
      {"empty time with values", head + ",300,250\n", AnalyserFormat::automatic, BreathTableStatus::bad_time,
       "line 4, field 1 (column 't'): empty"},
      {"minutes past 59", head + "0:75:00,300,250\n", AnalyserFormat::automatic, BreathTableStatus::bad_time,
       "'0:75:00' is not a time"},
      {"a word as time", head + "later,300,250\n", AnalyserFormat::automatic, BreathTableStatus::bad_time,
       "'later' is not a time"},
      {"unknown VO2 unit", "t,VO2\n,ml/kg/min\n0:01,30\n", AnalyserFormat::automatic, BreathTableStatus::bad_unit,
       "line 2, field 2 (column 'VO2'): unit 'ml/kg/min' is not one physio import converts (ml/min, l/min)"},
      {"unknown time unit", "t,VO2\nhours,ml/min\n1,300\n", AnalyserFormat::automatic, BreathTableStatus::bad_unit,
       "unit 'hours'"},
      {"duplicate VO2 column", "t,VO2,VO2\n0:01,300,300\n", AnalyserFormat::automatic,
       BreathTableStatus::duplicate_column, "column 'VO2' appears twice (line 1, field 2 and line 1, field 3)"},
      {"header and units, no breaths", "t,VO2\nhh:mm:ss,ml/min\n\n", AnalyserFormat::automatic,
       BreathTableStatus::no_breaths, "line 1 holds the COSMED header, but no breath rows follow"},
      {"garbage text", "\x01\x02 lorem ipsum\n%%%;;;\n", AnalyserFormat::automatic, BreathTableStatus::no_time_column,
       "no breath table"},
      {"only blank cells", ",,\n,,\n", AnalyserFormat::automatic, BreathTableStatus::empty, "empty"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.label);
    const DelimitedText d = split_delimited(c.text);
    const BreathTable t = read_breath_table(d.grid, {c.format});
    EXPECT_EQ(t.status, c.status) << t.message;
    EXPECT_NE(t.message.find(c.message), std::string::npos) << t.message;
    EXPECT_EQ(t.message.find('\n'), std::string::npos) << "one line";
    EXPECT_TRUE(t.breaths.empty());
  }
  EXPECT_EQ(read_breath_table(CellGrid{}).status, BreathTableStatus::empty);
}

// ---------------------------------------------------------------------------------------
// The layout reader, on cells as the xlsx reader gives them.

Cell text(std::string s) { return {CellKind::text, std::move(s)}; }
Cell number(std::string s) { return {CellKind::number, std::move(s)}; }
Cell date_time(std::string s) { return {CellKind::date_time, std::move(s)}; }

TEST(AnalyserTable, SheetCellsNumbersAndDayFractions) {
  // Row 1 header at column J (metadata in A..I missing: sparse), units, a missing row 3,
  // then t as a number formatted h:mm:ss (a day fraction), as text, and as a plain number
  // in a clock-unit column; a missing VCO2 cell; an exponent in a number.
  CellGrid g;
  g.rows.resize(7);
  g.rows[0] = {text("ID code:"), {}, {}, {}, {}, {}, {}, {}, {}, text("t"), text("VO2"), text("VCO2")};
  g.rows[1].resize(12);
  g.rows[1][9] = text("hh:mm:ss");
  g.rows[1][10] = text("ml/min");
  g.rows[3].resize(12);
  g.rows[3][9] = date_time("2.3148148148148147E-05");  // 0:00:02
  g.rows[3][10] = number("379.96390090194785");
  g.rows[3][11] = number("300.86701675292295");
  g.rows[4].resize(11);
  g.rows[4][9] = text("00:00:04");
  g.rows[4][10] = number("8.6436240535249362E2");
  g.rows[5].resize(12);
  g.rows[5][9] = number("9.2592592592592588E-05");  // 0:00:08 stored unformatted
  g.rows[5][10] = number("1317.4161083071426");
  g.rows[5][11] = number("1075.3913587329644");
  g.rows[6] = {text("Weight (Kg):")};
  const BreathTable t = read_breath_table(g);
  ASSERT_EQ(t.status, BreathTableStatus::ok) << t.message;
  EXPECT_EQ(t.format, AnalyserFormat::cosmed);
  EXPECT_EQ(t.time_column, 10u);
  EXPECT_EQ(t.time_unit, "hh:mm:ss");
  ASSERT_EQ(t.breaths.size(), 3u);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0], 4u);
  EXPECT_EQ(t.breaths[0].t_s, 2.0);
  EXPECT_EQ(t.breaths[1].t_s, 4.0);
  EXPECT_EQ(t.breaths[2].t_s, 8.0);
  EXPECT_EQ(t.breaths[0].vo2_ml_min, 379.96390090194785);
  EXPECT_EQ(t.breaths[1].vo2_ml_min, 864.36240535249362);
  EXPECT_EQ(t.breaths[1].vco2_ml_min, kNone);
  EXPECT_EQ(t.breaths[2].vco2_ml_min, 1075.3913587329644);

  // Messages name cells in A1 style.
  g.rows[5][10] = text("n/a");
  const BreathTable bad = read_breath_table(g);
  EXPECT_EQ(bad.status, BreathTableStatus::not_numeric);
  EXPECT_EQ(bad.row, 6u);
  EXPECT_EQ(bad.column, 11u);
  EXPECT_NE(bad.message.find("cell K6 (column 'VO2'): 'n/a' is not a number"), std::string::npos) << bad.message;

  // Day fractions round to the millisecond (Excel's time resolution), past a day too.
  CellGrid d;
  d.rows = {{text("t"), text("V'O2")},
            {date_time("5.5555555555555558E-05"), number("0.298")},  // 4.8 s
            {date_time("0.5"), number("0.3")},                       // 12:00:00
            {date_time("1.0000115740740741"), number("0.31")}};      // 24:00:01
  const BreathTable c = read_breath_table(d);
  ASSERT_EQ(c.status, BreathTableStatus::ok) << c.message;
  EXPECT_EQ(c.format, AnalyserFormat::cortex);
  ASSERT_EQ(c.breaths.size(), 3u);
  EXPECT_EQ(c.breaths[0].t_s, 4.8);
  EXPECT_EQ(c.breaths[1].t_s, 43200.0);
  EXPECT_EQ(c.breaths[2].t_s, 86401.0);
  // Written with fewer digits, x 86400 gives 0.9999999999999997, 1.4999999999999902 and
  // 3600.0000000000027: rounding to the millisecond recovers the times.
  CellGrid short_digits;
  short_digits.rows = {{text("t"), text("VO2")},
                       {date_time("1.157407407407407E-05"), number("300")},
                       {date_time("1.7361111111111E-05"), number("310")},
                       {date_time("0.0416666666666667"), number("320")}};
  const BreathTable sd = read_breath_table(short_digits);
  ASSERT_EQ(sd.status, BreathTableStatus::ok) << sd.message;
  ASSERT_EQ(sd.breaths.size(), 3u);
  EXPECT_EQ(sd.breaths[0].t_s, 1.0);
  EXPECT_EQ(sd.breaths[1].t_s, 1.5);
  EXPECT_EQ(sd.breaths[2].t_s, 3600.0);
  EXPECT_EQ(c.breaths[0].vo2_ml_min, 298.0);
  // A plain number without a clock unit is seconds.
  CellGrid s;
  s.rows = {{text("t"), text("VO2")}, {number("2.5"), number("300")}};
  const BreathTable sec = read_breath_table(s);
  ASSERT_EQ(sec.status, BreathTableStatus::ok) << sec.message;
  EXPECT_EQ(sec.breaths[0].t_s, 2.5);
}

// ---------------------------------------------------------------------------------------
// Breaths -> channels.

BreathTable table_of(const std::string& text) {
  const BreathTable t = read_breath_table(split_delimited(text).grid);
  EXPECT_EQ(t.status, BreathTableStatus::ok) << t.message;
  return t;
}

TEST(BreathChannels, HeartRateZeroIsNoSignal) {
  // All zeros (example_cosmed.xlsx has no HR belt): no hr_bpm column, said in a note.
  const BreathChannels all = breath_channels(table_of("t,VO2,HR\n0:01,300,0\n0:02,310,0\n"));
  ASSERT_EQ(all.status, BreathChannelStatus::ok) << all.message;
  EXPECT_EQ(all.find("hr_bpm"), nullptr);
  ASSERT_EQ(all.notes.size(), 1u);
  EXPECT_NE(all.notes[0].find("HR column 'HR' is all zeros (no heart-rate signal): hr_bpm omitted"), std::string::npos)
      << all.notes[0];
  // Some zeros: those breaths have no HR sample.
  const BreathChannels some = breath_channels(table_of("t,VO2,HR\n0:01,300,0\n0:02,310,95\n0:03,320,0\n"));
  const Channel* hr = some.find("hr_bpm");
  ASSERT_TRUE(hr);
  EXPECT_EQ(hr->series.t_s, (std::vector<double>{2}));
  EXPECT_EQ(hr->series.value, (std::vector<double>{95}));
  ASSERT_EQ(some.notes.size(), 1u);
  EXPECT_NE(some.notes[0].find("2 breaths with HR 0"), std::string::npos) << some.notes[0];
  // A column without any value is omitted with a note; a column the export lacks is not noted.
  const BreathChannels none = breath_channels(table_of("t,VO2,VCO2\n0:01,300,\n0:02,310,-\n"));
  EXPECT_EQ(none.find("vco2_ml_min"), nullptr);
  ASSERT_EQ(none.notes.size(), 1u);
  EXPECT_NE(none.notes[0].find("column 'VCO2' has no values"), std::string::npos) << none.notes[0];
}

TEST(BreathChannels, BreathsSharingATimeAreMergedIntoTheirMean) {
  const BreathChannels c = breath_channels(table_of(
      "t,VO2,VCO2,HR\n0:04,3500,3900,190\n0:05,3400,3800,191\n0:05,3600,,193\n0:05,3500,3700,0\n0:06,3550,3850,192\n"));
  ASSERT_EQ(c.status, BreathChannelStatus::ok) << c.message;
  EXPECT_EQ(c.rows, 3u);
  EXPECT_EQ(c.merged_breaths, 2u);
  const Channel* vo2 = c.find("vo2_ml_min");
  const Channel* vco2 = c.find("vco2_ml_min");
  const Channel* hr = c.find("hr_bpm");
  ASSERT_TRUE(vo2 && vco2 && hr);
  EXPECT_EQ(vo2->series.t_s, (std::vector<double>{4, 5, 6}));
  EXPECT_EQ(vo2->series.value, (std::vector<double>{3500, 3500, 3550}));
  EXPECT_EQ(vco2->series.value, (std::vector<double>{3900, 3750, 3850}));  // the missing one skipped
  EXPECT_EQ(hr->series.value, (std::vector<double>{190, 192, 192}));       // HR 0 skipped
  bool noted = false;
  for (const std::string& n : c.notes)
    noted = noted ||
            n.find("2 breaths shared a time with the one before (first: lines 3 to 5 at t = 5 s)") != std::string::npos;
  EXPECT_TRUE(noted) << c.notes.size();
  EXPECT_EQ(c.t_first_s, 4.0);
  EXPECT_EQ(c.t_last_s, 6.0);
}

TEST(BreathChannels, MassAddsPerKilogramChannelsAndTheCsvRoundTrips) {
  const BreathTable t = table_of(
      "t;VO2;VCO2;HR;Rf;VT;VE\n;ml/min;ml/min;bpm;b/min;l;l/"
      "min\n0:02;300;250;90;12;1,5;18\n0:05;330;270;92;13;1,6;20,8\n");
  const BreathChannels c = breath_channels(t, {75.0});
  ASSERT_EQ(c.status, BreathChannelStatus::ok) << c.message;
  std::vector<std::string> names;
  for (const Channel& ch : c.channels) names.push_back(ch.name);
  EXPECT_EQ(names, (std::vector<std::string>{"vo2_ml_min", "vco2_ml_min", "hr_bpm", "rf_bpm", "vt_l", "ve_l_min",
                                             "vo2_ml_min_kg", "vco2_ml_min_kg"}));
  EXPECT_EQ(c.find("vo2_ml_min_kg")->series.value, (std::vector<double>{300 / 75.0, 330 / 75.0}));
  EXPECT_EQ(c.find("vco2_ml_min_kg")->series.value, (std::vector<double>{250 / 75.0, 270 / 75.0}));

  const CsvText csv = format_session_csv(c.channels);
  ASSERT_EQ(csv.status, CsvStatus::ok) << csv.message;
  EXPECT_TRUE(csv.text.starts_with(
      "t,vo2_ml_min,vco2_ml_min,hr_bpm,rf_bpm,vt_l,ve_l_min,vo2_ml_min_kg,vco2_ml_min_kg\n2,300,250,90,12,1.5,18,4,"))
      << csv.text;
  const SessionCsv back = parse_session_csv(csv.text);
  ASSERT_EQ(back.status, CsvStatus::ok) << back.message;
  EXPECT_EQ(back.rows, 2u);
  EXPECT_EQ(back.find("ve_l_min")->series.value, (std::vector<double>{18, 20.8}));
  EXPECT_EQ(back.find("vo2_ml_min_kg")->series.value, c.find("vo2_ml_min_kg")->series.value);

  for (double bad : {0.0, -70.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    const BreathChannels b = breath_channels(t, {bad});
    EXPECT_EQ(b.status, BreathChannelStatus::bad_mass);
    EXPECT_TRUE(b.channels.empty());
  }
  EXPECT_EQ(breath_channels(BreathTable{}).status, BreathChannelStatus::no_breaths);
}

}  // namespace
}  // namespace physiod::signal
