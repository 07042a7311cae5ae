// The real physio binary: `physio kinetics` on whippr's example_cosmed breath-by-breath
// record (MIT, data/whippr/README.md) against whippr's published analysis of it
// (data/whippr/REFERENCE.md), with our defaults and with whippr's own cleaning formula and
// bins (which reproduce its figures); the JSON output; every bad input (exit code, one
// line on stderr, no output file left and an existing one untouched).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/process.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_data.h"

namespace physiod::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// whippr 0.1.4 on example_cosmed.xlsx (REFERENCE.md): 3 transitions of 360 s baseline +
// 360 s transition (onsets 360, 1080, 1800 s), cleaning at 0.95, 5-s bins, phase I 20 s,
// baseline 120 s, fit window 240 s.
struct Reference {
  double estimate, se, lower, upper;
};
constexpr Reference kBaseline{1026.24, 14.32, 996.68, 1055.79};
constexpr Reference kAmplitude{2062.08, 11.36, 2039.15, 2085.01};
constexpr Reference kTd{12.02, 1.04, 9.93, 14.11};
constexpr Reference kTau{22.71, 1.28, 20.13, 25.30};
constexpr double kResidualSd = 58.79;
constexpr int kDf = 42;
constexpr int kRemoved[3] = {14, 15, 13};

RunResult physio(const std::vector<std::string>& args, const std::string& stdin_text = {}) {
  std::vector<std::string> argv{PHYSIO_BIN};
  argv.insert(argv.end(), args.begin(), args.end());
  return run(argv, stdin_text);
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// The record as a session CSV: its header's first cell `t_s` renamed `t`.
std::string whippr_session() {
  const std::string bxb = read_test_data("whippr/example_cosmed_bxb.csv");
  EXPECT_TRUE(bxb.starts_with("t_s,")) << "changed: tests/data/whippr/example_cosmed_bxb.csv";
  return bxb.size() < 3 ? std::string() : "t" + bxb.substr(3);
}

const std::vector<std::string> kWhipprArgs = {"--output", "VO2_mlmin", "--onsets", "360,1080,1800", "--transition-s", "360",
                                              "--baseline-s", "120", "--phase1-s", "20", "--fit-window-s", "240",
                                              "--clean", "0.95", "--bin-s", "5"};

json run_whippr(const TempDir& dir, const std::vector<std::string>& extra, std::string* report = nullptr) {
  write_file(dir / "whippr.csv", whippr_session());
  std::vector<std::string> args{"kinetics", "--csv", (dir / "whippr.csv").string(), "--json", (dir / "k.json").string()};
  args.insert(args.end(), kWhipprArgs.begin(), kWhipprArgs.end());
  args.insert(args.end(), extra.begin(), extra.end());
  const RunResult r = physio(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  if (report) *report = r.out;
  return r.exit_code == 0 ? json::parse(read_file(dir / "k.json")) : json();
}

void print_beside_whippr(const char* title, const json& k) {
  std::cout << "[ measured ] " << title << " (whippr in brackets):\n";
  const auto row = [&](const char* term, const json& e, const Reference& w) {
    char line[200];
    std::snprintf(line, sizeof line, "[ measured ]   %-9s %8.2f (%8.2f)  SE %6.2f (%5.2f)  95 %% %8.2f to %8.2f (%8.2f to %8.2f)\n",
                  term, e["estimate"].get<double>(), w.estimate, e["se"].get<double>(), w.se, e["ci95"][0].get<double>(),
                  e["ci95"][1].get<double>(), w.lower, w.upper);
    std::cout << line;
  };
  row("baseline", k["baseline"], kBaseline);
  row("amplitude", k["amplitude"], kAmplitude);
  row("TD (s)", k["td_s"], kTd);
  row("tau (s)", k["tau_s"], kTau);
  std::cout << "[ measured ]   residual SD " << k["residual_sd"].get<double>() << " (" << kResidualSd << ") on " << k["df"]
            << " (" << kDf << ") df; removed " << k["outliers_removed"][0] << "/" << k["outliers_removed"][1] << "/"
            << k["outliers_removed"][2] << " (" << kRemoved[0] << "/" << kRemoved[1] << "/" << kRemoved[2] << ")\n";
}

// The analyser's own file, end to end: physio import of example_cosmed.xlsx, then physio
// kinetics with whippr's published settings on what it wrote (issue: "on example_cosmed.xlsx").
TEST(PhysioKinetics, FromTheCosmedXlsxThroughImport) {
  TempDir dir;
  const RunResult imp = physio({"import", test_data_path("whippr/example_cosmed.xlsx").string(), "-o",
                                (dir / "session.csv").string()});
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  std::vector<std::string> args{"kinetics", "--csv", (dir / "session.csv").string(), "--json", (dir / "k.json").string()};
  std::vector<std::string> settings = kWhipprArgs;
  settings[1] = "vo2_ml_min";  // the session CSV's name for the channel
  args.insert(args.end(), settings.begin(), settings.end());
  const RunResult r = physio(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json k = json::parse(read_file(dir / "k.json"));
  print_beside_whippr("example_cosmed.xlsx -> physio import -> physio kinetics", k);
  EXPECT_GE(k["td_s"]["estimate"].get<double>(), kTd.lower);
  EXPECT_LE(k["td_s"]["estimate"].get<double>(), kTd.upper);
  EXPECT_GE(k["tau_s"]["estimate"].get<double>(), kTau.lower);
  EXPECT_LE(k["tau_s"]["estimate"].get<double>(), kTau.upper);
  EXPECT_NEAR(k["amplitude"]["estimate"].get<double>(), kAmplitude.estimate, 0.03 * kAmplitude.estimate);
  EXPECT_NEAR(k["baseline"]["estimate"].get<double>(), kBaseline.estimate, 0.03 * kBaseline.estimate);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(k["outliers_removed"][i].get<int>(), kRemoved[i], 5) << "transition " << i + 1;
}

// Our defaults: the piecewise eq. 2.1 in the cleaning fits and bins centred on their times.
// Accepted: TD and tau inside whippr's 95 % intervals, baseline and amplitude within 3 %,
// the removed counts within 5 of whippr's each. (whippr counts one breath more per
// transition: it duplicates each window's first breath at the window start, and counts
// the copy of an outlier too; its window 2 and 3 also leave out the breath exactly on the
// boundary, which ours include.)
TEST(PhysioKinetics, WhipprRecordInsideWhipprsIntervals) {
  TempDir dir;
  std::string report;
  const json k = run_whippr(dir, {}, &report);
  ASSERT_FALSE(k.is_null());
  print_beside_whippr("example_cosmed VO2, physio kinetics defaults", k);
  const double td = k["td_s"]["estimate"], tau = k["tau_s"]["estimate"];
  EXPECT_GE(td, kTd.lower);
  EXPECT_LE(td, kTd.upper);
  EXPECT_GE(tau, kTau.lower);
  EXPECT_LE(tau, kTau.upper);
  EXPECT_NEAR(k["amplitude"]["estimate"].get<double>(), kAmplitude.estimate, 0.03 * kAmplitude.estimate);
  EXPECT_NEAR(k["baseline"]["estimate"].get<double>(), kBaseline.estimate, 0.03 * kBaseline.estimate);
  ASSERT_EQ(k["outliers_removed"].size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(k["outliers_removed"][i].get<int>(), kRemoved[i], 5) << "transition " << i + 1;
  EXPECT_EQ(k["df"], kDf);
  EXPECT_EQ(k["n_bins"], 45);
  EXPECT_EQ(k["baseline"]["n_bins"], 25);
  EXPECT_EQ(k["baseline"]["df"], 24);
  EXPECT_NEAR(k["residual_sd"].get<double>(), kResidualSd, 0.1 * kResidualSd);

  // The report on stdout: the four terms, the counts, the residual SD.
  for (const char* s : {"baseline", "amplitude", "TD (s)", "tau (s)", "95 % interval", "transition 1 at 360 s: 238 breaths",
                        "residual SD", "on 42 degrees of freedom"})
    EXPECT_NE(report.find(s), std::string::npos) << s << " missing from:\n" << report;
  std::cout << report;

  // The JSON: the contract's members and the extras.
  for (const char* key : {"baseline", "amplitude", "td_s", "tau_s", "outliers_removed", "residual_sd", "df", "n_bins",
                          "transitions", "options", "bins", "software", "mrt_s", "rss"})
    EXPECT_TRUE(k.contains(key)) << key;
  EXPECT_TRUE(k["software"].get<std::string>().starts_with("physiod ")) << k["software"];
  EXPECT_EQ(k["transitions"][1]["baseline_fit"], "exponential");
  EXPECT_EQ(k["transitions"][0]["baseline_fit"], "constant");
  EXPECT_EQ(k["transitions"][0]["removed_t_s"].size(), k["outliers_removed"][0].get<std::size_t>());
  EXPECT_EQ(k["transitions"][0]["breaths"], 238);
  EXPECT_EQ(k["options"]["bins"], "nearest");
  EXPECT_EQ(k["bins"]["t_s"].size(), k["bins"]["value"].size());
  EXPECT_EQ(k["bins"]["t_s"].front(), -360.0);
  EXPECT_EQ(k["bins"]["t_s"].back(), 360.0);
  EXPECT_NEAR(k["mrt_s"].get<double>(), td + tau, 1e-9);
  EXPECT_EQ(fs::exists(dir / "k.json"), true);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 2u) << "the CSV and the JSON, no temporary file left";
}

// whippr's own cleaning formula (the exponential continued before TD) and its bins
// ((t - 5, t], labelled at the end): its published figures to the last printed digit.
TEST(PhysioKinetics, WhipprSettingsReproduceWhipprsFigures) {
  TempDir dir;
  const json k = run_whippr(dir, {"--clean-model", "whippr", "--bins", "ceiling"});
  ASSERT_FALSE(k.is_null());
  print_beside_whippr("example_cosmed VO2, --clean-model whippr --bins ceiling", k);
  const auto same = [](const json& e, const Reference& w, const char* term) {
    SCOPED_TRACE(term);
    EXPECT_NEAR(e["estimate"].get<double>(), w.estimate, 0.005 + 1e-9);
    EXPECT_NEAR(e["se"].get<double>(), w.se, 0.005 + 1e-9);
    EXPECT_NEAR(e["ci95"][0].get<double>(), w.lower, 0.005 + 1e-9);
    EXPECT_NEAR(e["ci95"][1].get<double>(), w.upper, 0.005 + 1e-9);
  };
  same(k["baseline"], kBaseline, "baseline");
  same(k["amplitude"], kAmplitude, "amplitude");
  same(k["td_s"], kTd, "TD");
  same(k["tau_s"], kTau, "tau");
  EXPECT_NEAR(k["residual_sd"].get<double>(), kResidualSd, 0.005 + 1e-9);
  EXPECT_EQ(k["df"], kDf);
  // 13/14/13: one fewer than whippr's 14/15/13 in transitions 1 and 2 (the duplicated
  // first breath, see above); within 1 of whippr's each.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(k["outliers_removed"][i].get<int>(), kRemoved[i], 1) << "transition " << i + 1;
}

TEST(PhysioKinetics, JsonToStdoutAndCsvFromStdin) {
  const RunResult r = physio({"kinetics", "--csv", "-", "--output", "VO2_mlmin", "--onsets", "360,1080,1800", "--json", "-"},
                             whippr_session());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json k = json::parse(r.out);  // only the JSON on stdout
  EXPECT_EQ(k["kind"], "mono_exponential_kinetics");
  EXPECT_EQ(k["output"], "VO2_mlmin");
  EXPECT_NE(r.err.find("tau (s)"), std::string::npos) << "the report goes to stderr: " << r.err;
  // The local rule and no cleaning run too, and leave TD and tau within 3 s of whippr's.
  for (const char* clean : {"local", "none"}) {
    const RunResult c = physio({"kinetics", "--csv", "-", "--output", "VO2_mlmin", "--onsets", "360,1080,1800", "--clean",
                                clean, "--json", "-"},
                               whippr_session());
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const json j = json::parse(c.out);
    std::cout << "[ measured ] --clean " << clean << ": TD " << j["td_s"]["estimate"] << " s, tau " << j["tau_s"]["estimate"]
              << " s, removed " << j["outliers_removed"] << '\n';
    EXPECT_NEAR(j["td_s"]["estimate"].get<double>(), kTd.estimate, 3.0);
    EXPECT_NEAR(j["tau_s"]["estimate"].get<double>(), kTau.estimate, 3.0);
  }
}

// ---------------------------------------------------------------------------------------

TEST(PhysioKinetics, BadInputFailsWithOneLineAndNoOutputFile) {
  const std::string good = whippr_session();
  ASSERT_FALSE(good.empty());
  // Cut mid-row (the row after t = 1900 s keeps only its first two cells), or at a row
  // boundary before the end of transition 3 (its window runs to 2160 s).
  const std::size_t row_1900 = good.find("\n1900,");
  ASSERT_NE(row_1900, std::string::npos);
  const std::size_t next_row = good.find('\n', row_1900 + 1);
  const std::string cut_mid_row = good.substr(0, good.find(',', good.find(',', next_row) + 1));
  const std::string cut_at_row = good.substr(0, next_row + 1);
  // A flat record: no response for the fits to find.
  std::string flat = "t,VO2_mlmin\n";
  for (int t = 1; t <= 2160; t += 3) flat += std::to_string(t) + ",1000\n";

  struct Case {
    const char* name;
    std::string csv;                // written to in.csv, @ in args
    std::vector<std::string> args;  // after "kinetics"
    int exit_code;
    const char* message;
  };
  const std::vector<std::string> std_args = {"--csv", "@", "--output", "VO2_mlmin", "--onsets", "360,1080,1800"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = std_args;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const std::vector<Case> cases = {
      {"empty file", "", std_args, 1, "empty file: no header row"},
      {"header only", "t,VO2_mlmin\n", std_args, 1, "a header and no data rows"},
      {"truncated mid-row", cut_mid_row, std_args, 1, "2 cells, the header has 6"},
      {"truncated at a row", cut_at_row, std_args, 1,
       "transition 3 (onset 1800 s) runs to 2160 s, past the end of the record (last breath at 1900 s)"},
      {"missing column", good, {"--csv", "@", "--output", "vo2_ml_min", "--onsets", "360"}, 1,
       "no column 'vo2_ml_min' (columns: Rf_bpm, VT_l, VE_lmin, VO2_mlmin, VCO2_mlmin)"},
      {"a transition past the end", good, {"--csv", "@", "--output", "VO2_mlmin", "--onsets", "360,1080,2000"}, 1,
       "transition 3 (onset 2000 s) runs to 2360 s, past the end of the record (last breath at 2160 s)"},
      {"a transition before the start", good, {"--csv", "@", "--output", "VO2_mlmin", "--onsets", "100"}, 1,
       "transition 1 (onset 100 s) starts at -260 s, before the record"},
      {"non-numeric cell", "t,VO2_mlmin\n1,800\n4,lots\n", std_args, 1, "line 3, column 'VO2_mlmin': 'lots' is not a number"},
      {"time backwards", "t,VO2_mlmin\n1,800\n4,810\n3,820\n", std_args, 1, "time goes backwards"},
      {"flat record: cleaning fit", flat, std_args, 1, "transition 1 (onset 360 s): outlier cleaning failed: transition phase:"},
      {"flat record: final fit", flat, with({"--clean", "none"}), 1, "the mono-exponential fit failed"},
      {"unreadable file", "", {"--csv", "/nonexistent/k.csv", "--output", "VO2_mlmin", "--onsets", "360"}, 1,
       "cannot read '/nonexistent/k.csv': No such file or directory"},
      {"no --onsets", good, {"--csv", "@", "--output", "VO2_mlmin"}, 2, "--onsets T1,T2,... is required"},
      {"no --output", good, {"--csv", "@", "--onsets", "360"}, 2, "--output COL is required"},
      {"no --csv", good, {"--output", "VO2_mlmin", "--onsets", "360"}, 2, "--csv FILE is required"},
      {"onsets not numbers", good, with({"--onsets", "360,abc"}), 2, "bad value '360,abc' for --onsets"},
      {"onsets empty item", good, with({"--onsets", "360,,1080"}), 2, "bad value '360,,1080' for --onsets"},
      {"onsets decreasing", good, with({"--onsets", "1080,360"}), 2, "the onsets must increase"},
      {"fit window past the transition", good, with({"--fit-window-s", "400"}), 2,
       "the fit window must end after phase I (20 s) and within the transition (360 s)"},
      {"baseline longer than the window", good, with({"--baseline-s", "400"}), 2, "the baseline (400 s) must be positive"},
      {"negative seconds", good, with({"--phase1-s", "-5"}), 2, "bad value '-5' for --phase1-s"},
      {"bad clean level", good, with({"--clean", "1.5"}), 2, "bad value '1.5' for --clean"},
      {"bad clean model", good, with({"--clean-model", "spline"}), 2, "bad value 'spline' for --clean-model"},
      {"bad baseline fit", good, with({"--baseline-fit", "linear,exponential,exponential"}), 2, "bad value 'linear,"},
      {"baseline fits per onset", good, with({"--baseline-fit", "constant"}), 2, "1 baseline fits for 3 onsets"},
      {"bad bins", good, with({"--bins", "floor"}), 2, "bad value 'floor' for --bins"},
      {"zero bin", good, with({"--bin-s", "0"}), 2, "the bin must be positive"},
      {"unknown option", good, with({"--level", "0.9"}), 2, "unknown option '--level'"},
      {"positional argument", good, with({"extra"}), 2, "unexpected argument 'extra'"},
      {"option without value", good, with({"--bin-s"}), 2, "option --bin-s needs a value"},
  };
  TempDir dir;
  const std::string in = (dir / "in.csv").string(), out = (dir / "out.json").string();
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    write_file(in, c.csv);
    std::vector<std::string> args{"kinetics", "--json", out};
    for (const std::string& a : c.args) args.push_back(a == "@" ? in : a);
    for (const bool existing : {false, true}) {
      fs::remove(out);
      if (existing) write_file(out, "old\n");
      const RunResult r = physio(args);
      EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
      EXPECT_EQ(lines(r.err), 1) << "one line on stderr: " << r.err;
      EXPECT_TRUE(r.err.starts_with("physio kinetics: ")) << r.err;
      EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
      EXPECT_TRUE(r.out.empty()) << r.out;
      if (existing) EXPECT_EQ(read_file(out), "old\n") << "an existing output is left alone";
      else EXPECT_FALSE(fs::exists(out)) << "no output file on failure";
      std::size_t files = 0;
      for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
      EXPECT_EQ(files, existing ? 2u : 1u) << "no temporary file left";
    }
  }
}

TEST(PhysioKinetics, UnwritableOutputIsOneLineAndExitOne) {
  TempDir dir;
  write_file(dir / "whippr.csv", whippr_session());
  const RunResult r = physio({"kinetics", "--csv", (dir / "whippr.csv").string(), "--output", "VO2_mlmin", "--onsets",
                              "360,1080,1800", "--json", (dir / "no" / "such" / "dir.json").string()});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "no report when the result could not be written: " << r.out;
}

}  // namespace
}  // namespace physiod::test
