// Session CSV: parsing (table-driven, garbage included), gridding an input/output pair
// onto the 1-s grid, and the formatter's round trip.
#include "model/signal/session_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "model/text/utf8.h"

namespace physiod::signal {
namespace {

TEST(SessionCsv, ParsesSparseRowsIntoOneSeriesPerColumn) {
  // `t` need not be first, time need not start at 0, equal times across rows are allowed
  // when they carry different channels.
  const SessionCsv c = parse_session_csv(
      "phase,t,vo2_ml_min,hr_bpm\n"
      "0,12.5,,\n"
      ",14,800.5,90\n"
      ",17.25,810,\n"
      "2,20,,\n"
      ",20,850,95\n"
      ",22,-1e2,\n");
  ASSERT_EQ(c.status, CsvStatus::ok) << c.message;
  EXPECT_EQ(c.rows, 6u);
  EXPECT_DOUBLE_EQ(c.t_first_s, 12.5);
  EXPECT_DOUBLE_EQ(c.t_last_s, 22.0);
  EXPECT_EQ(c.column_names(), (std::vector<std::string>{"phase", "vo2_ml_min", "hr_bpm"}));
  const Channel* phase = c.find("phase");
  const Channel* vo2 = c.find("vo2_ml_min");
  const Channel* hr = c.find("hr_bpm");
  ASSERT_TRUE(phase && vo2 && hr);
  EXPECT_EQ(c.find("t"), nullptr);
  EXPECT_EQ(c.find("nope"), nullptr);
  EXPECT_EQ(phase->series.t_s, (std::vector<double>{12.5, 20}));
  EXPECT_EQ(phase->series.value, (std::vector<double>{0, 2}));
  EXPECT_EQ(vo2->series.t_s, (std::vector<double>{14, 17.25, 20, 22}));
  EXPECT_EQ(vo2->series.value, (std::vector<double>{800.5, 810, 850, -100}));
  EXPECT_EQ(hr->series.t_s, (std::vector<double>{14, 20}));
}

TEST(SessionCsv, AcceptsCrlfBomBlanksQuotesAndNoFinalNewline) {
  for (const std::string& text : {
           std::string("\xEF\xBB\xBFt,a\r\n1,2\r\n3,4"),
           std::string("t,a\n1,2\n3,4\n"),
           std::string("\n  \nt , a \n\n1 ,\t2\n\r\n 3, 4 \n\n"),
           std::string("\"t\",\"a\"\r\n\"1\",2\r\n3,\"4\"\r\n"),
           std::string("t,a\n+1,2\n3,4.\n"),
       }) {
    const SessionCsv c = parse_session_csv(text);
    ASSERT_EQ(c.status, CsvStatus::ok) << c.message << " in " << text;
    ASSERT_EQ(c.channels.size(), 1u);
    EXPECT_EQ(c.channels[0].name, "a");
    EXPECT_EQ(c.channels[0].series.t_s, (std::vector<double>{1, 3}));
    EXPECT_EQ(c.channels[0].series.value, (std::vector<double>{2, 4}));
  }
  // A quoted name may hold a comma and a quote.
  const SessionCsv q = parse_session_csv("t,\"vo2, \"\"raw\"\"\"\n1,2\n");
  ASSERT_EQ(q.status, CsvStatus::ok) << q.message;
  EXPECT_EQ(q.channels[0].name, "vo2, \"raw\"");
  // A row with only a time is a time marker, not an error.
  const SessionCsv marker = parse_session_csv("t,a\n1,\n2,5\n");
  ASSERT_EQ(marker.status, CsvStatus::ok);
  EXPECT_EQ(marker.rows, 2u);
  EXPECT_EQ(marker.channels[0].series.t_s, (std::vector<double>{2}));
}

struct BadCase {
  const char* name;
  std::string text;
  CsvStatus status;
  std::size_t line;
  const char* column;   // "" when the error is about the whole row
  const char* message;  // a substring the message must hold
};

TEST(SessionCsv, RefusesBadFilesNamingLineAndColumn) {
  const std::vector<BadCase> cases = {
      {"empty", "", CsvStatus::empty, 0, "", "empty file"},
      {"bom only", "\xEF\xBB\xBF", CsvStatus::empty, 0, "", "empty file"},
      {"blank lines only", "\n \r\n\t\n", CsvStatus::empty, 0, "", "empty file"},
      {"header only", "t,a\n", CsvStatus::no_rows, 1, "", "no data rows"},
      {"no t column", "time,a\n1,2\n", CsvStatus::no_time_column, 1, "t", "no 't' column"},
      {"t_s is not t", "t_s,a\n1,2\n", CsvStatus::no_time_column, 1, "t", "no 't' column"},
      {"duplicate column", "t,a,b,a\n1,2,3,4\n", CsvStatus::duplicate_column, 1, "a", "columns 2 and 4"},
      {"duplicate t", "t,a,t\n1,2,3\n", CsvStatus::duplicate_column, 1, "t", "appears twice"},
      {"unnamed column", "t,,a\n1,2,3\n", CsvStatus::bad_header, 1, "", "column 2 has no name"},
      {"trailing comma in header", "t,a,\n1,2,\n", CsvStatus::bad_header, 1, "", "column 3 has no name"},
      {"unterminated quote in header", "t,\"a\n1,2\n", CsvStatus::unterminated_quote, 1, "", "closing quote"},
      {"short row", "t,a,b\n1,2,3\n4,5\n", CsvStatus::bad_row_length, 3, "", "2 cells, the header has 3"},
      {"long row", "t,a\n1,2,3\n", CsvStatus::bad_row_length, 2, "", "3 cells, the header has 2"},
      {"decimal comma", "t,a\n1,2,5\n", CsvStatus::bad_row_length, 2, "", "3 cells"},
      {"unterminated quote in row", "t,a\n1,\"2\n", CsvStatus::unterminated_quote, 2, "", "closing quote"},
      {"word", "t,a\n1,2\n2,abc\n", CsvStatus::not_numeric, 3, "a", "line 3, column 'a': 'abc' is not a number"},
      {"trailing garbage", "t,a\n1,1.5x\n", CsvStatus::not_numeric, 2, "a", "'1.5x'"},
      {"hex", "t,a\n1,0x10\n", CsvStatus::not_numeric, 2, "a", "'0x10'"},
      {"two signs", "t,a\n1,+-1\n", CsvStatus::not_numeric, 2, "a", "'+-1'"},
      {"double minus", "t,a\n1,--1\n", CsvStatus::not_numeric, 2, "a", "'--1'"},
      {"lone sign", "t,a\n1,-\n", CsvStatus::not_numeric, 2, "a", "'-'"},
      {"inner blank", "t,a\n1,1 2\n", CsvStatus::not_numeric, 2, "a", "'1 2'"},
      {"after quote", "t,a\n1,\"2\"x\n", CsvStatus::not_numeric, 2, "a", "'2x'"},
      {"nan", "t,a\n1,nan\n", CsvStatus::not_finite, 2, "a", "not a finite number"},
      {"NaN", "t,a\n1,NaN\n", CsvStatus::not_finite, 2, "a", "not a finite number"},
      {"inf", "t,a\n1,inf\n", CsvStatus::not_finite, 2, "a", "not a finite number"},
      {"-infinity", "t,a\n1,-Infinity\n", CsvStatus::not_finite, 2, "a", "not a finite number"},
      {"overflow", "t,a\n1,1e999\n", CsvStatus::not_finite, 2, "a", "out of the range"},
      {"empty t", "t,a\n1,2\n,3\n", CsvStatus::empty_time, 3, "t", "every row needs a time"},
      {"t word", "t,a\nnoon,3\n", CsvStatus::not_numeric, 2, "t", "column 't': 'noon'"},
      {"t nan", "t,a\nnan,3\n", CsvStatus::not_finite, 2, "t", "not a finite number"},
      {"t backwards", "t,a\n1,2\n5,3\n4.5,4\n", CsvStatus::time_backwards, 4, "t",
       "time goes backwards (t = 4.5 s after t = 5 s on line 3)"},
      {"same channel twice at one time", "t,a,b\n1,2,\n1,3,\n", CsvStatus::duplicate_sample, 3, "a",
       "a second value at t = 1 s (line 2 has one)"},
      {"line numbers count blank and CRLF lines", "t,a\r\n\r\n1,2\r\n\r\n2,x\r\n", CsvStatus::not_numeric, 5, "a",
       "line 5"},
      {"binary garbage", std::string("t,a\n\x01\x02\xff,\x7f\n", 10), CsvStatus::not_numeric, 2, "t", "not a number"},
      {"NUL in a cell", std::string("t,a\n1,2\0\n", 9), CsvStatus::not_numeric, 2, "a", "not a number"},
      // A column name that is not UTF-8 (a PNG, a Latin-1 export) is named, escaped, on one
      // line of UTF-8, instead of reaching the JSON writers (issue 13).
      {"no header newline garbage", "\x89PNG\r\n\x1a\n", CsvStatus::bad_header, 1, "\\x89PNG",
       "the name of column 1, '\\x89PNG', is not UTF-8 (byte 1)"},
      {"column name not UTF-8", "t,vo2_ml_min\xff\n1,2\n", CsvStatus::bad_header, 1, "vo2_ml_min\\xff",
       "line 1: the name of column 2, 'vo2_ml_min\\xff', is not UTF-8 (byte 11)"},
      {"column name with a lone continuation byte", "t,a\x80" "b\n1,2\n", CsvStatus::bad_header, 1, "a\\x80b",
       "column 2, 'a\\x80b', is not UTF-8 (byte 2)"},
  };
  for (const BadCase& b : cases) {
    SCOPED_TRACE(b.name);
    const SessionCsv c = parse_session_csv(b.text);
    EXPECT_EQ(c.status, b.status) << c.message;
    EXPECT_EQ(c.line, b.line) << c.message;
    EXPECT_EQ(c.column, b.column) << c.message;
    EXPECT_NE(c.message.find(b.message), std::string::npos) << c.message;
    EXPECT_TRUE(c.channels.empty());
    EXPECT_EQ(c.message.find('\n'), std::string::npos) << "one-line messages";
    EXPECT_TRUE(text::is_valid_utf8(c.message)) << c.message;
  }
}

TEST(SessionCsv, SurvivesRandomGarbage) {
  // Seed 7, std::mt19937 (its sequence is fixed by the standard): random bytes drawn
  // mostly from the CSV alphabet, so some inputs get far into the parser.
  std::mt19937 gen(7);
  const std::string alphabet = "t,a\n\r\"0123456789.-+eE naif\xEF\xBB\xBF";
  int parsed = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    std::string text = trial % 2 ? "t,a\n" : "";
    const std::size_t len = gen() % 60;
    for (std::size_t i = 0; i < len; ++i) {
      text += gen() % 8 ? alphabet[gen() % alphabet.size()] : static_cast<char>(gen() % 256);
    }
    const SessionCsv c = parse_session_csv(text);
    if (c.status == CsvStatus::ok) {
      ++parsed;
      for (const Channel& ch : c.channels) {
        ASSERT_EQ(ch.series.t_s.size(), ch.series.value.size());
        for (std::size_t i = 0; i < ch.series.t_s.size(); ++i) {
          ASSERT_TRUE(std::isfinite(ch.series.t_s[i]) && std::isfinite(ch.series.value[i]));
          if (i > 0) {
            ASSERT_GT(ch.series.t_s[i], ch.series.t_s[i - 1]);
          }
        }
      }
    } else {
      ASSERT_FALSE(c.message.empty());
    }
  }
  EXPECT_GT(parsed, 0);
}

// ---------------------------------------------------------------------------------------

TEST(SessionCsvGrid, StartsWhereBothChannelsHaveAValueAndEndsAtTheLastOutput) {
  // Input events from 40 s, irregular breaths from 41.5 s to 50.5 s.
  const Series input{{40.0, 44.0, 47.5}, {0.0, 2.0, 1.0}};
  const Series output{{41.5, 44.0, 47.0, 50.5}, {10.0, 16.0, 13.0, 20.0}};
  const GriddedPair g = grid_input_output(input, output);
  ASSERT_EQ(g.status, GridStatus::ok) << g.message;
  EXPECT_DOUBLE_EQ(g.grid.t0_s, 41.5);
  EXPECT_DOUBLE_EQ(g.grid.step_s, 1.0);
  ASSERT_EQ(g.grid.n, 10u);  // 41.5 .. 50.5
  EXPECT_EQ(g.input, (std::vector<double>{0, 0, 0, 2, 2, 2, 1, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(g.output[0], 10.0);
  EXPECT_DOUBLE_EQ(g.output[1], 10.0 + 6.0 * 1.0 / 2.5);
  EXPECT_DOUBLE_EQ(g.output[5], 16.0 - 3.0 * 2.5 / 3.0);  // t = 46.5, between the breaths at 44 and 47 s
  EXPECT_DOUBLE_EQ(g.output[9], 20.0);

  // Output first: the grid starts at the first input event.
  const GriddedPair late = grid_input_output(Series{{43.0}, {1.0}}, output);
  ASSERT_EQ(late.status, GridStatus::ok);
  EXPECT_DOUBLE_EQ(late.grid.t0_s, 43.0);
  EXPECT_EQ(late.grid.n, 8u);  // 43 .. 50
  EXPECT_EQ(late.input, std::vector<double>(8, 1.0));

  // The last output on the grid is kept even when (t_end - t0) / step rounds below an
  // integer: (0.7 - 0.1) / 0.1 = 5.999999999999999 in doubles.
  const GriddedPair exact = grid_input_output(Series{{0.1}, {1.0}}, Series{{0.1, 0.7}, {1, 2}}, 0.1);
  EXPECT_EQ(exact.grid.n, 7u);
}

TEST(SessionCsvGrid, RefusesEmptyAndDisjointChannels) {
  const Series some{{0, 1}, {1, 2}};
  EXPECT_EQ(grid_input_output(Series{}, some).status, GridStatus::empty_input);
  EXPECT_EQ(grid_input_output(some, Series{}).status, GridStatus::empty_output);
  const GriddedPair disjoint = grid_input_output(Series{{10.0}, {1.0}}, some);
  EXPECT_EQ(disjoint.status, GridStatus::no_overlap);
  EXPECT_NE(disjoint.message.find("before the input's first"), std::string::npos) << disjoint.message;
  EXPECT_EQ(grid_input_output(some, some, 0.0).status, GridStatus::bad_step);
  EXPECT_EQ(grid_input_output(some, Series{{0, 2, 1}, {1, 2, 3}}).status, GridStatus::resample_failed);
}

TEST(SessionCsvGrid, InputAloneRunsToTheEndOfTheRecord) {
  const GriddedPair g = grid_input(Series{{5.0, 7.0}, {0.0, 2.0}}, 9.5);
  ASSERT_EQ(g.status, GridStatus::ok) << g.message;
  EXPECT_DOUBLE_EQ(g.grid.t0_s, 5.0);
  EXPECT_EQ(g.input, (std::vector<double>{0, 0, 2, 2, 2}));
  EXPECT_TRUE(g.output.empty());
  EXPECT_EQ(grid_input(Series{{5.0}, {1.0}}, 4.0).status, GridStatus::no_overlap);
}

// ---------------------------------------------------------------------------------------

TEST(SessionCsvFormat, RoundTripsSparseChannelsExactly) {
  const std::vector<Channel> channels = {
      {"phase", {{-3.0, 120.0, 400.125}, {0, 2, 1}}},
      {"vo2_ml_min", {{0.1, 2.7, 120.0, 1e6 / 3.0}, {1.0 / 3.0, 1e-300, -2.5e17, 812.0000000000001}}},
      {"odd, \"name\"", {{2.7}, {-0.0}}},
  };
  const CsvText text = format_session_csv(channels);
  ASSERT_EQ(text.status, CsvStatus::ok) << text.message;
  EXPECT_TRUE(text.text.starts_with("t,phase,vo2_ml_min,\"odd, \"\"name\"\"\"\n-3,0,,\n0.1,,0.3333333333333333,\n"))
      << text.text;
  const SessionCsv back = parse_session_csv(text.text);
  ASSERT_EQ(back.status, CsvStatus::ok) << back.message;
  EXPECT_EQ(back.rows, 6u);  // -3, 0.1, 2.7, 120 (shared), 400.125, 333333.3
  ASSERT_EQ(back.channels.size(), channels.size());
  for (std::size_t c = 0; c < channels.size(); ++c) {
    EXPECT_EQ(back.channels[c].name, channels[c].name);
    EXPECT_EQ(back.channels[c].series.t_s, channels[c].series.t_s);
    EXPECT_EQ(back.channels[c].series.value, channels[c].series.value);
  }
}

TEST(SessionCsvFormat, RefusesWhatCouldNotBeReadBack) {
  const Series ok{{1}, {2}};
  const double nan = std::nan("");
  struct Case {
    const char* name;
    std::vector<Channel> channels;
    CsvStatus status;
  };
  const std::vector<Case> cases = {
      {"empty name", {{"", ok}}, CsvStatus::bad_header},
      {"named t", {{"t", ok}}, CsvStatus::bad_header},
      {"line break", {{"a\nb", ok}}, CsvStatus::bad_header},
      {"duplicate", {{"a", ok}, {"a", ok}}, CsvStatus::duplicate_column},
      {"lengths", {{"a", {{1, 2}, {3}}}}, CsvStatus::bad_row_length},
      {"nan value", {{"a", {{1}, {nan}}}}, CsvStatus::not_finite},
      {"inf time", {{"a", {{HUGE_VAL}, {1}}}}, CsvStatus::not_finite},
      {"not increasing", {{"a", {{2, 2}, {1, 1}}}}, CsvStatus::time_backwards},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const CsvText t = format_session_csv(c.channels);
    EXPECT_EQ(t.status, c.status);
    EXPECT_FALSE(t.message.empty());
    EXPECT_TRUE(t.text.empty());
  }
  EXPECT_EQ(format_session_csv({}).text, "t\n");
}

// The text columns (phase_name beside the code; a breath's verdict and flags) hold text:
// read as it is, never as numbers, written quoted where RFC 4180 needs it; any other
// column holding text is still refused.
TEST(SessionCsvFormat, TextColumnsRoundTripAndOthersStayNumeric) {
  const std::vector<Channel> numbers{{"phase", {{0.0, 10.0}, {0.0, 2.0}}}, {"vo2_ml_min", {{4.5}, {812.25}}}};
  const std::vector<TextChannel> texts{{"phase_name", {0.0, 10.0}, {"rest", "ascending"}},
                                       {"verdict", {4.5}, {"outlier"}},
                                       {"flags", {4.5}, {"hr_low;vo2 \"high\", twice"}}};
  const CsvText t = format_session_csv(numbers, texts);
  ASSERT_EQ(t.status, CsvStatus::ok) << t.message;
  EXPECT_EQ(t.text,
            "t,phase,vo2_ml_min,phase_name,verdict,flags\n"
            "0,0,,rest,,\n"
            "4.5,,812.25,,outlier,\"hr_low;vo2 \"\"high\"\", twice\"\n"
            "10,2,,ascending,,\n");
  const SessionCsv back = parse_session_csv(t.text);
  ASSERT_EQ(back.status, CsvStatus::ok) << back.message;
  ASSERT_EQ(back.channels.size(), 2u);
  EXPECT_EQ(back.channels[0].series.value, numbers[0].series.value);
  ASSERT_EQ(back.texts.size(), 3u);
  for (std::size_t i = 0; i < texts.size(); ++i) {
    EXPECT_EQ(back.texts[i].name, texts[i].name);
    EXPECT_EQ(back.texts[i].t_s, texts[i].t_s);
    EXPECT_EQ(back.texts[i].value, texts[i].value);
  }
  EXPECT_EQ(back.find("phase_name"), nullptr) << "a text column is not a numeric channel";
  EXPECT_EQ(parse_session_csv("t,phase,note\n0,0,rest\n").status, CsvStatus::not_numeric);
  EXPECT_EQ(format_session_csv(numbers, {{"note", {0.0}, {"x"}}}).status, CsvStatus::bad_header);
  EXPECT_EQ(format_session_csv(numbers, {{"flags", {0.0}, {"a\nb"}}}).status, CsvStatus::bad_row_length);
  EXPECT_EQ(parse_session_csv("t,verdict\n1,kept\n1,outlier\n").status, CsvStatus::duplicate_sample);
}

}  // namespace
}  // namespace physiod::signal
