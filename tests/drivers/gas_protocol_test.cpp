// The gas analyser's framer and "breath-csv" protocol, table-driven: each case is a
// labelled byte stream and the events it must give, fed whole, byte by byte and in
// seeded random chunks (the result must not depend on how reads split the stream).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "drivers/gas/breath_text_protocol.h"
#include "drivers/gas/line_framer.h"
#include "drivers/gas/protocol.h"

namespace physiod::drivers::gas {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// One line per event: "header", "breath t=.. vo2=.. vco2=.. hr=.. [flag; ...]", "dropped: why".
std::string describe(const ProtocolEvent& e) {
  switch (e.kind) {
    case ProtocolEvent::Kind::header: return "header";
    case ProtocolEvent::Kind::dropped: return "dropped: " + e.message;
    case ProtocolEvent::Kind::breath: break;
  }
  const signal::BreathRecord& b = e.breath;
  std::string s = "breath t=" + num(b.t_s);
  if (b.vo2_ml_min) s += " vo2=" + num(*b.vo2_ml_min);
  if (b.vco2_ml_min) s += " vco2=" + num(*b.vco2_ml_min);
  if (b.hr_bpm) s += " hr=" + num(*b.hr_bpm);
  for (const std::string& f : b.flags) s += " [" + f + "]";
  return s;
}

struct Outcome {
  std::vector<std::string> events;
  ProtocolCounters counters;
};

enum class Split { whole, bytes, random };

Outcome run(const std::string& stream, const std::string& column_map, Split split) {
  ProtocolCreated p = make_protocol("breath-csv", {column_map, 64});
  EXPECT_TRUE(p.protocol) << p.message;
  Outcome r;
  if (!p.protocol) return r;
  std::vector<ProtocolEvent> out;
  const auto* data = reinterpret_cast<const std::uint8_t*>(stream.data());
  std::mt19937 rng(7);
  for (std::size_t i = 0; i < stream.size();) {
    std::size_t n = stream.size() - i;
    if (split == Split::bytes) n = 1;
    if (split == Split::random) n = std::min<std::size_t>(n, std::uniform_int_distribution<std::size_t>(1, 9)(rng));
    p.protocol->feed({data + i, n}, 42, out);
    i += n;
  }
  for (const ProtocolEvent& e : out) r.events.push_back(describe(e));
  r.counters = p.protocol->counters();
  return r;
}

struct Case {
  const char* label;
  std::string stream;
  std::vector<std::string> events;
  std::uint64_t garbage_lines = 0, overlong_lines = 0;
  std::string column_map = "";
};

std::string binary_burst(unsigned seed, std::size_t n) {
  std::mt19937 rng(seed);
  std::string s;
  for (std::size_t i = 0; i < n; ++i) s.push_back(static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng)));
  return s;
}

const std::vector<Case>& cases() {
  static const std::vector<Case> k = {
      {"clean comma stream", "t,VO2,VCO2,HR\n3.1,1500,1200,120\n6.2,1510.5,1210,121\n",
       {"header", "breath t=3.1 vo2=1500 vco2=1200 hr=120", "breath t=6.2 vo2=1510.5 vco2=1210 hr=121"}},
      {"semicolons and decimal commas", "t;VO2;VCO2\n12,5;1500,25;1200\n",
       {"header", "breath t=12.5 vo2=1500.25 vco2=1200"}},
      {"tabs and h:mm:ss time", "t\tVO2\tHR\n0:01:05\t1500\t120\n1:00:00,5\t1400\t110\n",
       {"header", "breath t=65 vo2=1500 hr=120", "breath t=3600.5 vo2=1400 hr=110"}},
      {"m:ss time", "t,VO2\n1:05,900\n", {"header", "breath t=65 vo2=900"}},
      {"names in any case, quoted, padded", "\"T\" , \"vo2\" ,Vco2\n 2 , 800 , 700 \n",
       {"header", "breath t=2 vo2=800 vco2=700"}},
      {"CRLF and lone CR line ends", "t,VO2\r\n1,1000\r2,1100\r\n", {"header", "breath t=1 vo2=1000", "breath t=2 vo2=1100"}},
      {"garbage line before the header", std::string("\x01\x02\xfe\x03\n") + "t,VO2\n1,1000\n",
       {"header", "breath t=1 vo2=1000"}, 1},
      {"garbage inside a line drops that line only", std::string("t,VO2\n1,10\x05") + "00\n2,1100\n",
       {"header", "breath t=2 vo2=1100"}, 1},
      {"garbage between lines", std::string("t,VO2\n1,1000\n\x7f\x7f\x01\x02\n2,1100\n"),
       {"header", "breath t=1 vo2=1000", "breath t=2 vo2=1100"}, 1},
      {"lost header: data before it is dropped", "1,1000\n2,1100\nt,VO2\n3,1200\n",
       {"dropped: no header yet", "dropped: no header yet", "header", "breath t=3 vo2=1200"}},
      {"a new header replaces the old", "t,VO2\n1,1000\nt,HR,VO2\n2,120,1100\n",
       {"header", "breath t=1 vo2=1000", "header", "breath t=2 vo2=1100 hr=120"}},
      {"truncated line: too few fields", "t,VO2,VCO2\n1,1000\n2,1100,900\n",
       {"header", "dropped: 2 fields, the header has 3", "breath t=2 vo2=1100 vco2=900"}},
      {"too many fields", "t,VO2\n1,1000,5\n", {"header", "dropped: 3 fields, the header has 2"}},
      {"truncated at the end of the stream: no record", "t,VO2\n1,1000\n2,11", {"header", "breath t=1 vo2=1000"}},
      {"overlong line is discarded, bounded", "t,VO2\n" + std::string(200, '9') + "\n2,1100\n",
       {"header", "breath t=2 vo2=1100"}, 0, 1},
      {"non-numeric field drops the breath", "t,VO2,VCO2\n1,abc,900\n2,1000,800\n",
       {"header", "dropped: vo2_ml_min 'abc' is not a number", "breath t=2 vo2=1000 vco2=800"}},
      {"NaN and inf are not numbers", "t,VO2\n1,nan\n2,inf\n",
       {"header", "dropped: vo2_ml_min 'nan' is not a number", "dropped: vo2_ml_min 'inf' is not a number"}},
      {"empty cell is an absent channel", "t,VO2,VCO2,HR\n1,,900,\n", {"header", "breath t=1 vco2=900"}},
      {"neither VO2 nor VCO2 in a row", "t,VO2,VCO2\n1,,\n", {"header", "dropped: neither VO2 nor VCO2"}},
      {"missing t", "t,VO2\n,1000\n", {"header", "dropped: t '' is not a time"}},
      {"bad time", "t,VO2\n1:75,1000\n", {"header", "dropped: t '1:75' is not a time"}},
      {"header without VO2 or VCO2", "t,HR\n1,120\n", {"dropped: header without a VO2 or VCO2 column", "dropped: no header yet"}},
      {"text line without t", "hello,world\n", {"dropped: not a header: no 't' column"}},
      {"out-of-range values are flagged, not dropped", "t,VO2,HR\n1,1000,312\n",
       {"header", "breath t=1 vo2=1000 hr=312 [hr_bpm 312 outside 25..250]"}},
      {"time going backwards is flagged", "t,VO2\n10,1000\n5,1000\n",
       {"header", "breath t=10 vo2=1000", "breath t=5 vo2=1000 [t_s went backwards (5 after 10)]"}},
      {"invalid UTF-8 is garbage", "t,VO2\n1,10\xc3\x28\n\xe0\x80\x80,5\n2,1100\n",
       {"header", "breath t=2 vo2=1100"}, 2},
      {"UTF-8 column names are kept", "t,VO2,Temp \xc2\xb0" "C\n1,1000,21\n", {"header", "breath t=1 vo2=1000"}},
      // A header that is not UTF-8 never becomes column names (which reach the log and
      // health): the framer drops it as garbage, and the rows wait for a header (issue 13).
      {"a header line that is not UTF-8 is garbage", "t,VO2\xff\n1,1000\n", {"dropped: no header yet"}, 1},
      {"named column map", "Zeit;V'O2;HF\n3;1200;99\n", {"header", "breath t=3 vo2=1200 hr=99"}, 0, 0,
       "t_s=Zeit,vo2_ml_min=V'O2,hr_bpm=HF"},
      {"positional column map needs no header", "4,1300\nTime,Oxygen\n5,1400\n",
       {"breath t=4 vo2=1300", "breath t=5 vo2=1400"}, 0, 0, "t_s=#1,vo2_ml_min=#2"},
  };
  return k;
}

TEST(GasProtocol, TableOfStreams) {
  for (const Case& c : cases()) {
    for (Split split : {Split::whole, Split::bytes, Split::random}) {
      const Outcome r = run(c.stream, c.column_map, split);
      EXPECT_EQ(r.events, c.events) << c.label << " (split " << static_cast<int>(split) << ")";
      if (c.garbage_lines || c.overlong_lines) {
        EXPECT_EQ(r.counters.garbage_lines, c.garbage_lines) << c.label;
        EXPECT_EQ(r.counters.overlong_lines, c.overlong_lines) << c.label;
        EXPECT_GT(r.counters.bytes_discarded, 0u) << c.label;
      }
      EXPECT_EQ(r.counters.bytes, c.stream.size()) << c.label;
      std::uint64_t breaths = 0, dropped = 0;
      for (const std::string& e : c.events) breaths += e.starts_with("breath"), dropped += e.starts_with("dropped");
      EXPECT_EQ(r.counters.breaths, breaths) << c.label;
      EXPECT_EQ(r.counters.dropped_lines, dropped) << c.label;
    }
  }
}

TEST(GasProtocol, BinaryBurstIsCountedAsGarbage) {
  const std::string burst = binary_burst(3, 300);
  // What a wrong baud rate gives: random bytes. Seed 3, 300 bytes. Lines made only of
  // printable ASCII by chance may survive the framer; the protocol then drops them.
  const Outcome r = run("t,VO2\n1,1000\n" + burst + "\n2,1100\n", "", Split::random);
  std::printf("[ measured ] 300 random bytes: %llu garbage lines, %llu bytes discarded, %llu dropped lines\n",
              static_cast<unsigned long long>(r.counters.garbage_lines),
              static_cast<unsigned long long>(r.counters.bytes_discarded),
              static_cast<unsigned long long>(r.counters.dropped_lines));
  EXPECT_GT(r.counters.garbage_lines, 0u);
  EXPECT_GT(r.counters.bytes_discarded, 250u);
  EXPECT_EQ(r.counters.breaths, 2u);
  ASSERT_GE(r.events.size(), 3u);
  EXPECT_EQ(r.events.front(), "header");
  EXPECT_EQ(r.events[1], "breath t=1 vo2=1000");
  EXPECT_EQ(r.events.back(), "breath t=2 vo2=1100");
}

TEST(GasProtocol, ColumnMapErrorsAreClear) {
  const struct {
    const char* map;
    const char* says;
  } bad[] = {
      {"vo2", "not field=NAME"},          {"oxygen=VO2", "unknown field 'oxygen'"},
      {"t_s=#0,vo2_ml_min=#2", "#1..#1000"}, {"t_s=#1,vo2_ml_min=VO2", "names or positions"},
      {"vo2_ml_min=#2", "needs t_s"},     {"t_s=#1,hr_bpm=#2", "needs vo2_ml_min or vco2_ml_min"},
      {"t_s=a,t_s=b", "mapped twice"},
  };
  for (const auto& b : bad) {
    const ProtocolCreated p = make_protocol("breath-csv", {b.map, 512});
    EXPECT_FALSE(p.protocol) << b.map;
    EXPECT_NE(p.message.find(b.says), std::string::npos) << b.map << ": " << p.message;
  }
  EXPECT_NE(make_protocol("cosmed-rt", {}).message.find("unknown protocol 'cosmed-rt' (known: breath-csv)"),
            std::string::npos);
}

TEST(GasProtocol, WriterAndReaderRoundTrip) {
  signal::BreathRecord b;
  b.t_s = 12.25;
  b.vo2_ml_min = 1234.5;
  b.vco2_ml_min = 1100.25;
  b.hr_bpm = 131;
  b.rer = 0.891;
  const std::string stream = format_breath_header() + "\n" + format_breath_line(b) + "\n";
  ProtocolCreated p = make_protocol("breath-csv", {});
  std::vector<ProtocolEvent> out;
  p.protocol->feed({reinterpret_cast<const std::uint8_t*>(stream.data()), stream.size()}, 7, out);
  ASSERT_EQ(out.size(), 2u);
  const signal::BreathRecord& r = out[1].breath;
  EXPECT_EQ(r.t_s, b.t_s);
  EXPECT_EQ(r.vo2_ml_min, b.vo2_ml_min);
  EXPECT_EQ(r.vco2_ml_min, b.vco2_ml_min);
  EXPECT_EQ(r.hr_bpm, b.hr_bpm);
  EXPECT_EQ(r.rer, b.rer);
  EXPECT_FALSE(r.vt_l.has_value());
  EXPECT_EQ(r.received_ns, 7);
}

TEST(LineFramer, ResetForgetsAPartialLine) {
  LineFramer f(64);
  std::vector<std::string> lines;
  auto keep = [&](std::string_view l) { lines.emplace_back(l); };
  const std::string a = "12,3", b = "t,VO2\n";
  f.feed({reinterpret_cast<const std::uint8_t*>(a.data()), a.size()}, keep);
  f.reset();
  f.feed({reinterpret_cast<const std::uint8_t*>(b.data()), b.size()}, keep);
  EXPECT_EQ(lines, std::vector<std::string>{"t,VO2"});
}

}  // namespace
}  // namespace physiod::drivers::gas
