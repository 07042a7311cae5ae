// The real physio binary: `physio fit` on a synthetic session from a known FIR system
// (gain recovered), every bad input (exit code and one clear line), the `physio predict`
// round trip (same fit figure), and the whippr breath-by-breath record (real data).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>

#include "model/signal/session_csv.h"
#include "tests/support/process.h"
#include "tests/support/rng.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_data.h"

namespace physiod::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------
// A synthetic stair session from a known system.
//
// Truth, on the integer seconds s = 0..kDuration of the session: a first-order response
// with delay, as an FIR of 400 lags, g(k) = K (e^{-(k-d-1)/tau} - e^{-(k-d)/tau}) for
// k > d (0 before), d = 8 s, tau = 30 s, K = 400 ml/min per unit of input, so
// sum g = K (1 - e^{-392/30}) (the gain) and the step response reaches 75 % of it at
// d + tau ln 4 = 49.6 s; y(s) = 900 + sum_k g(k) u(s - k), with u = 0 before s = 0.
// Input: phase codes (rest 0, ascending 2, descending 1), a change event at integer
// seconds, rest for the first 200-300 s (the baseline of fit's default offset), then
// blocks of 120-300 s cycling ascending, rest, descending, rest.
// Output: one "breath" every 2 to 4 s (uniform), the first 0-3 s after the session
// start; its value is the truth interpolated at the breath time plus N(0, 25^2) noise.
// Rows are sparse (an event row has only `phase`, a breath row `vo2_ml_min` and, every
// third breath, `hr_bpm`), and the session time starts at 47 s, not 0.
// Random numbers: tests/support/rng.h with the seed given.
constexpr std::uint32_t kSeed = 20240607;
constexpr double kSessionStartS = 47.0;
constexpr int kDurationS = 1800;
constexpr int kDelayS = 8;
constexpr double kTauS = 30.0;
constexpr double kGainPerUnit = 400.0;  // ml/min per unit of phase code
constexpr double kRestVo2 = 900.0;       // ml/min
constexpr double kNoiseSd = 25.0;        // ml/min
constexpr int kTrueOrder = 400;

struct Synthetic {
  std::string csv;
  double true_gain = 0.0;
};

Synthetic synthetic_session(std::uint32_t seed) {
  Rng rng(seed);
  Synthetic s;
  std::vector<double> g(kTrueOrder + 1, 0.0);  // g[k], k = 1..400
  for (int k = kDelayS + 1; k <= kTrueOrder; ++k)
    g[k] = kGainPerUnit * (std::exp(-(k - kDelayS - 1) / kTauS) - std::exp(-(k - kDelayS) / kTauS));
  for (double x : g) s.true_gain += x;

  std::vector<double> u(kDurationS + 1, 0.0);
  std::vector<std::pair<int, double>> events{{0, 0.0}};
  const double levels[] = {2.0, 0.0, 1.0, 0.0};
  int at = 200 + static_cast<int>(100 * rng.uniform());
  for (int i = 0; at < kDurationS; ++i) {
    events.push_back({at, levels[i % 4]});
    at += 120 + static_cast<int>(180 * rng.uniform());
  }
  for (std::size_t e = 0; e < events.size(); ++e)
    for (int t = events[e].first; t <= kDurationS; ++t) u[static_cast<std::size_t>(t)] = events[e].second;
  std::vector<double> y(kDurationS + 1, kRestVo2);
  for (int t = 0; t <= kDurationS; ++t)
    for (int k = 1; k <= kTrueOrder && k <= t; ++k) y[static_cast<std::size_t>(t)] += g[k] * u[static_cast<std::size_t>(t - k)];

  std::ostringstream csv;
  csv << "t,phase,vo2_ml_min,hr_bpm\n";
  char row[128];
  std::size_t next_event = 0;
  int breath = 0;
  for (double tb = 3.0 * rng.uniform(); tb < kDurationS; tb += 2.0 + 2.0 * rng.uniform(), ++breath) {
    while (next_event < events.size() && events[next_event].first <= tb) {
      std::snprintf(row, sizeof row, "%.3f,%g,,\n", kSessionStartS + events[next_event].first, events[next_event].second);
      csv << row;
      ++next_event;
    }
    const auto i = static_cast<std::size_t>(tb);
    const double w = tb - static_cast<double>(i);
    const double value = (1.0 - w) * y[i] + w * y[i + 1] + kNoiseSd * rng.normal();
    if (breath % 3 == 0)
      std::snprintf(row, sizeof row, "%.3f,,%.2f,%d\n", kSessionStartS + tb, value, 80 + breath % 40);
    else
      std::snprintf(row, sizeof row, "%.3f,,%.2f,\n", kSessionStartS + tb, value);
    csv << row;
  }
  s.csv = csv.str();
  return s;
}

RunResult physio(const std::vector<std::string>& args, const std::string& stdin_text = {}) {
  std::vector<std::string> argv{PHYSIO_BIN};
  argv.insert(argv.end(), args.begin(), args.end());
  return run(argv, stdin_text);
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// ---------------------------------------------------------------------------------------

TEST(PhysioFit, RecoversTheGainOfAKnownSystemFromIrregularSparseBreaths) {
  TempDir dir;
  const Synthetic s = synthetic_session(kSeed);
  write_file(dir / "session.csv", s.csv);

  const RunResult r = physio({"fit", "--csv", (dir / "session.csv").string(), "--input", "phase", "--output", "vo2_ml_min"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1) << "a one-line summary: " << r.err;
  EXPECT_NE(r.err.find("ss kernel"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("gain"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("time index"), std::string::npos) << r.err;
  const json m = json::parse(r.out);  // the model JSON on stdout
  EXPECT_EQ(m["kind"], "fir");
  EXPECT_EQ(m["kernel"], "ss");
  EXPECT_EQ(m["order"], 400);
  EXPECT_EQ(m["tuning"], "ml");
  EXPECT_EQ(m["input"], "phase");
  EXPECT_EQ(m["output"], "vo2_ml_min");
  EXPECT_TRUE(m["software"].get<std::string>().starts_with("physiod ")) << m["software"];
  EXPECT_EQ(m["impulse_response"].size(), 400u);

  // Tolerances: the gain within 5 % of the truth (the fit of this seed is about 1 %
  // off: noise, and the 2-4 s breaths interpolated to 1 s); the Time Index within 10 s
  // of the truth's 49.6 s (the grid starts at the first breath, a fraction of a second
  // off the integer event times); the baseline near the rest value.
  const double gain = m["gain"];
  std::cout << "synthetic: true gain " << s.true_gain << ", fitted " << gain << ", time index "
            << m["time_index_s"].get<double>() << " s, fit " << m["fit"].get<double>() << '\n';
  EXPECT_NEAR(gain, s.true_gain, 0.05 * s.true_gain);
  EXPECT_NEAR(m["time_index_s"].get<double>(), kDelayS + kTauS * std::log(4.0), 10.0);
  EXPECT_NEAR(m["baseline"]["output"].get<double>(), kRestVo2, 10.0);
  EXPECT_GT(m["fit"].get<double>(), 0.8);
  // The 1-s grid runs from the first breath (0-3 s) to the last (within 4 s of the end).
  EXPECT_GE(m["n_samples"].get<int>(), kDurationS - 7);
  EXPECT_LE(m["n_samples"].get<int>(), kDurationS);
}

TEST(PhysioFit, OptionsStdinAndAJsonFile) {
  TempDir dir;
  const Synthetic s = synthetic_session(kSeed);
  // From stdin, TC kernel tuned by GCV, constant offset, the JSON to a file.
  const RunResult r = physio({"fit", "--csv", "-", "--input", "phase", "--output", "vo2_ml_min", "--kernel", "tc",
                              "--tune", "gcv", "--offset", "constant", "--order", "200", "--json",
                              (dir / "m.json").string()},
                             s.csv);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << "the JSON went to the file";
  const json m = json::parse(read_file(dir / "m.json"));
  EXPECT_EQ(m["kernel"], "tc");
  EXPECT_EQ(m["tuning"], "gcv");
  EXPECT_EQ(m["offset"], "constant");
  EXPECT_EQ(m["order"], 200);
  EXPECT_NEAR(m["gain"].get<double>(), s.true_gain, 0.1 * s.true_gain);

  // Fixed hyperparameters: the values given are the ones used; --json - is stdout.
  const RunResult f = physio({"fit", "--csv=-", "--input=phase", "--output=vo2_ml_min", "--tune", "fixed", "--lambda",
                              "0.95", "--c", "2", "--sigma2", "400", "--order", "150", "--json", "-"},
                             s.csv);
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const json fixed = json::parse(f.out);
  EXPECT_EQ(fixed["hyperparameters"]["lambda"], 0.95);
  EXPECT_EQ(fixed["hyperparameters"]["c"], 2.0);
  EXPECT_EQ(fixed["hyperparameters"]["sigma2"], 400.0);

  // A short record (the first 400 s): the order is capped and the summary says so.
  std::string head;
  std::istringstream in(s.csv);
  for (std::string line; std::getline(in, line);) {
    if (!head.empty() && std::stod(line) >= kSessionStartS + 400.0) break;
    head += line + '\n';
  }
  const RunResult capped = physio({"fit", "--csv", "-", "--input", "phase", "--output", "vo2_ml_min"}, head);
  ASSERT_EQ(capped.exit_code, 0) << capped.err;
  EXPECT_NE(capped.err.find("order capped"), std::string::npos) << capped.err;
  EXPECT_EQ(lines(capped.err), 1) << capped.err;
}

// ---------------------------------------------------------------------------------------

struct BadCase {
  const char* name;
  std::string csv;                 // written to in.csv (unused when args name another file)
  std::vector<std::string> args;   // after "fit"; @ is replaced by the path of in.csv
  int exit_code;
  const char* message;             // substring of the one stderr line
};

TEST(PhysioFit, BadInputFailsWithOneClearLine) {
  // A valid 200-s header + rows generator, to spoil one thing at a time.
  auto rows = [](int n, bool vary, const std::string& spoil_at_50 = "") {
    std::string s = "t,phase,vo2_ml_min\n";
    for (int i = 0; i < n; ++i) {
      if (i == 50 && !spoil_at_50.empty()) {
        s += spoil_at_50 + "\n";
        continue;
      }
      s += std::to_string(10 + 2 * i) + "," + (vary && i > 40 && i < 70 ? "2" : "0") + "," +
           std::to_string(800 + (i % 7) * 3) + "\n";
    }
    return s;
  };
  const std::vector<std::string> std_args{"--csv", "@", "--input", "phase", "--output", "vo2_ml_min"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = std_args;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const std::vector<BadCase> cases = {
      {"missing input column", rows(200, true), {"--csv", "@", "--input", "speed_kmh", "--output", "vo2_ml_min"}, 1,
       "no column 'speed_kmh' (columns: phase, vo2_ml_min)"},
      {"missing output column", rows(200, true), {"--csv", "@", "--input", "phase", "--output", "vco2"}, 1,
       "no column 'vco2'"},
      {"non-numeric cell", rows(200, true, "110,0,high"), std_args, 1, "line 52, column 'vo2_ml_min': 'high' is not a number"},
      {"time backwards", rows(200, true, "5,0,800"), std_args, 1, "line 52, column 't': time goes backwards"},
      {"NaN", rows(200, true, "110,0,NaN"), std_args, 1, "'NaN' is not a finite number"},
      {"inf", rows(200, true, "110,inf,800"), std_args, 1, "column 'phase': 'inf' is not a finite number"},
      {"wrong cell count", rows(200, true, "110,0"), std_args, 1, "line 52: 2 cells, the header has 3"},
      {"no t column", "time,phase,vo2_ml_min\n1,0,800\n", std_args, 1, "no 't' column"},
      {"empty file", "", std_args, 1, "empty file"},
      {"fewer samples than needed", rows(20, true), std_args, 1, "only 39 samples of 'vo2_ml_min' on the 1-s grid"},
      {"constant input", rows(200, false), std_args, 1, "input 'phase' is constant (0 over all 399 samples)"},
      {"no overlap", "t,phase,vo2_ml_min\n1,,800\n2,,810\n3,1,\n", std_args, 1, "before the input's first"},
      {"unreadable file", "", {"--csv", "/nonexistent/physio/in.csv", "--input", "phase", "--output", "vo2_ml_min"}, 1,
       "cannot read '/nonexistent/physio/in.csv': No such file or directory"},
      {"a directory", "", {"--csv", "/", "--input", "phase", "--output", "vo2_ml_min"}, 1, "is a directory"},
      {"unknown option", rows(200, true), with({"--frobnicate", "3"}), 2, "unknown option '--frobnicate'"},
      {"positional argument", rows(200, true), with({"extra"}), 2, "unexpected argument 'extra'"},
      {"bad order", rows(200, true), with({"--order", "many"}), 2, "bad value 'many' for --order"},
      {"negative order", rows(200, true), with({"--order", "-5"}), 2, "bad value '-5' for --order"},
      {"bad kernel", rows(200, true), with({"--kernel", "gauss"}), 2, "bad value 'gauss' for --kernel (want tc|ss|dc|di|auto)"},
      {"bad tuning", rows(200, true), with({"--tune", "bayes"}), 2, "bad value 'bayes' for --tune"},
      {"bad noise", rows(200, true), with({"--noise", "white"}), 2, "bad value 'white' for --noise"},
      {"lambda outside (0,1)", rows(200, true), with({"--lambda", "1.5"}), 2, "bad value '1.5' for --lambda"},
      {"lambda not a number", rows(200, true), with({"--lambda", "0.9x"}), 2, "bad value '0.9x' for --lambda"},
      {"rho outside (-1,1)", rows(200, true), with({"--rho", "-1"}), 2, "bad value '-1' for --rho"},
      {"c zero", rows(200, true), with({"--c", "0"}), 2, "bad value '0' for --c"},
      {"sigma2 nan", rows(200, true), with({"--sigma2", "nan"}), 2, "bad value 'nan' for --sigma2"},
      {"bad offset", rows(200, true), with({"--offset", "mean"}), 2, "bad value 'mean' for --offset"},
      {"bad prewindow", rows(200, true), with({"--prewindow", "drop"}), 2, "bad value 'drop' for --prewindow"},
      {"bad baseline samples", rows(200, true), with({"--baseline-samples", "0"}), 2, "bad value '0' for --baseline-samples"},
      {"option without value", rows(200, true), with({"--order"}), 2, "option --order needs a value"},
      {"no --csv", "", {"--input", "phase", "--output", "vo2_ml_min"}, 2, "--csv FILE is required"},
      {"no --output", rows(200, true), {"--csv", "@", "--input", "phase"}, 2, "--output COL is required"},
      {"input is output", rows(200, true), {"--csv", "@", "--input", "phase", "--output", "phase"}, 2,
       "name the same column"},
  };
  TempDir dir;
  const std::string path = (dir / "in.csv").string();
  for (const BadCase& b : cases) {
    SCOPED_TRACE(b.name);
    write_file(path, b.csv);
    std::vector<std::string> args{"fit"};
    for (const std::string& a : b.args) args.push_back(a == "@" ? path : a);
    const RunResult r = physio(args);
    EXPECT_EQ(r.exit_code, b.exit_code) << r.err;
    EXPECT_EQ(lines(r.err), 1) << "one line on stderr: " << r.err;
    EXPECT_TRUE(r.err.starts_with("physio fit: ")) << r.err;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << "no model on failure";
  }
}

// ---------------------------------------------------------------------------------------

double fit_from_stderr(const std::string& err) {
  const std::string key = "physio predict: fit ";
  const auto at = err.find(key);
  return at == std::string::npos ? NAN : std::strtod(err.c_str() + at + key.size(), nullptr);
}

TEST(PhysioPredict, ReproducesTheFitOfTheEstimationData) {
  TempDir dir;
  const Synthetic s = synthetic_session(kSeed);
  write_file(dir / "session.csv", s.csv);
  const std::string csv = (dir / "session.csv").string(), model = (dir / "m.json").string();
  ASSERT_EQ(physio({"fit", "--csv", csv, "--input", "phase", "--output", "vo2_ml_min", "--json", model}).exit_code, 0);
  const json m = json::parse(read_file(model));

  const RunResult r = physio({"predict", "--model", model, "--csv", csv, "--input", "phase", "--output", "vo2_ml_min",
                              "-o", (dir / "p.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NEAR(fit_from_stderr(r.err), m["fit"].get<double>(), 1e-6) << r.err;

  // The CSV: t, the input, the prediction, the measured output, on the fit's grid; the fit
  // ratio recomputed from its columns is the model's.
  const signal::SessionCsv p = signal::parse_session_csv(read_file(dir / "p.csv"));
  ASSERT_EQ(p.status, signal::CsvStatus::ok) << p.message;
  EXPECT_EQ(p.column_names(), (std::vector<std::string>{"phase", "vo2_ml_min_predicted", "vo2_ml_min"}));
  ASSERT_EQ(static_cast<int>(p.rows), m["n_samples"].get<int>());
  const auto& y_hat = p.find("vo2_ml_min_predicted")->series.value;
  const auto& y = p.find("vo2_ml_min")->series.value;
  double mean = 0.0, err2 = 0.0, spread2 = 0.0;
  for (double v : y) mean += v / static_cast<double>(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    err2 += (y_hat[i] - y[i]) * (y_hat[i] - y[i]);
    spread2 += (y[i] - mean) * (y[i] - mean);
  }
  EXPECT_NEAR(1.0 - std::sqrt(err2 / spread2), m["fit"].get<double>(), 1e-9);
  EXPECT_DOUBLE_EQ(p.t_last_s - p.t_first_s, static_cast<double>(p.rows - 1)) << "a 1-s grid";

  // Without a measured output: to stdout, from the first input event to the file's last row.
  const RunResult alone = physio({"predict", "--model", model, "--csv", csv});
  ASSERT_EQ(alone.exit_code, 0) << alone.err;
  EXPECT_TRUE(alone.err.empty()) << alone.err;
  const signal::SessionCsv q = signal::parse_session_csv(alone.out);
  ASSERT_EQ(q.status, signal::CsvStatus::ok) << q.message;
  EXPECT_EQ(q.column_names(), (std::vector<std::string>{"phase", "vo2_ml_min_predicted"}));
  EXPECT_DOUBLE_EQ(q.t_first_s, kSessionStartS);
  const signal::SessionCsv in = signal::parse_session_csv(s.csv);
  EXPECT_EQ(q.rows, static_cast<std::size_t>(std::floor(in.t_last_s - kSessionStartS)) + 1);
}

TEST(PhysioPredict, BadInputFailsWithOneClearLine) {
  TempDir dir;
  const Synthetic s = synthetic_session(kSeed);
  write_file(dir / "session.csv", s.csv);
  const std::string csv = (dir / "session.csv").string(), model = (dir / "m.json").string();
  ASSERT_EQ(physio({"fit", "--csv", csv, "--input", "phase", "--output", "vo2_ml_min", "--json", model}).exit_code, 0);
  json broken = json::parse(read_file(model));
  broken["impulse_response"].erase(3);
  write_file(dir / "broken.json", broken.dump());
  write_file(dir / "garbage.json", "{\"kind\": fir}");
  struct Case {
    std::vector<std::string> args;
    int exit_code;
    const char* message;
  };
  const std::vector<Case> cases = {
      {{"--model", (dir / "none.json").string(), "--csv", csv}, 1, "cannot read"},
      {{"--model", (dir / "garbage.json").string(), "--csv", csv}, 1, "not valid JSON"},
      {{"--model", (dir / "broken.json").string(), "--csv", csv}, 1, "member 'impulse_response' has 399 values"},
      {{"--model", model, "--csv", csv, "--input", "speed"}, 1, "no column 'speed'"},
      {{"--model", model, "--csv", csv, "--output", "vco2"}, 1, "no column 'vco2'"},
      {{"--model", model, "--csv", (dir / "none.csv").string()}, 1, "cannot read"},
      {{"--model", model}, 2, "--csv FILE is required"},
      {{"--csv", csv}, 2, "--model MODEL.json is required"},
      {{"--model", model, "--csv", csv, "--kernel", "ss"}, 2, "unknown option '--kernel'"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args{"predict"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const RunResult r = physio(args);
    SCOPED_TRACE(c.message);
    EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

// ---------------------------------------------------------------------------------------
// Real breath-by-breath data: whippr's example_cosmed (MIT, see data/whippr/README.md),
// 754 breaths over 36 min of 3 square-wave transitions: 20 W until 360 s, then 90 % of
// the gas-exchange threshold until 720 s, and so on (steps up at 360, 1080 and 1800 s,
// down at 720 and 1440 s). The file has no work rate and the README gives only the low
// one in watts, so the input is the square wave in units of the step (0 low, 1 high):
// the FIR gain is then the VO2 amplitude in ml/min, comparable to whippr's mono-
// exponential amplitude A = 2062 ml/min and its TD + tau ln 4 = 12.0 + 22.7 x 1.386
// = 43.5 s (the Time Index of its step response; data/whippr/REFERENCE.md).

// whippr's example_cosmed VO2 with the work-rate square wave of its protocol as the input
// channel (0 before 360 s, 1 for 360-720 s, 0, 1 from 1080 s, 0 from 1440 s, 1 from 1800 s),
// written as a session CSV into `dir`.
std::filesystem::path write_whippr_session(const TempDir& dir) {
  const std::string bxb = read_test_data("whippr/example_cosmed_bxb.csv");
  // Its columns are t_s,Rf_bpm,VT_l,VE_lmin,VO2_mlmin,VCO2_mlmin: name the time `t` and
  // it reads as a session CSV.
  EXPECT_TRUE(bxb.starts_with("t_s,")) << bxb.substr(0, 80);
  const signal::SessionCsv raw = signal::parse_session_csv("t" + bxb.substr(3));
  EXPECT_EQ(raw.status, signal::CsvStatus::ok) << raw.message;
  const signal::Channel* vo2 = raw.find("VO2_mlmin");
  EXPECT_TRUE(vo2);
  if (!vo2) return {};
  EXPECT_EQ(vo2->series.t_s.size(), 754u);
  const std::vector<signal::Channel> session = {
      {"work_rate", {{0, 360, 720, 1080, 1440, 1800}, {0, 1, 0, 1, 0, 1}}},
      {"vo2_ml_min", vo2->series},
  };
  const signal::CsvText text = signal::format_session_csv(session);
  EXPECT_EQ(text.status, signal::CsvStatus::ok) << text.message;
  write_file(dir / "whippr_session.csv", text.text);
  return dir / "whippr_session.csv";
}

TEST(PhysioFit, WhipprBreathByBreathRecord) {
  TempDir dir;
  ASSERT_FALSE(write_whippr_session(dir).empty());

  const RunResult r = physio({"fit", "--csv", (dir / "whippr_session.csv").string(), "--input", "work_rate",
                              "--output", "vo2_ml_min", "--json", (dir / "m.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json m = json::parse(read_file(dir / "m.json"));
  const double gain = m["gain"], fit = m["fit"], ti = m["time_index_s"];
  std::vector<double> g = m["impulse_response"], sd = m["impulse_response_sd"], step = m["step_response"];
  std::size_t peak = 0;
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g[k] > g[peak]) peak = k;
  std::size_t onset = 0;  // first lag with g above 10 % of its peak
  while (onset < g.size() && g[onset] < 0.1 * g[peak]) ++onset;
  auto share = [&](std::size_t a, std::size_t b) {  // lags a..b (1-based) as a fraction of the gain
    double s = 0.0;
    for (std::size_t k = a; k <= b && k <= g.size(); ++k) s += g[k - 1];
    return s / gain;
  };
  double min_g = 0.0;
  for (double v : g) min_g = std::min(min_g, v);

  std::cout << "whippr example_cosmed, work_rate (0/1) -> vo2_ml_min, physio fit defaults:\n"
            << "  " << r.err << "  kernel " << m["kernel"] << ", lambda " << m["hyperparameters"]["lambda"] << ", c "
            << m["hyperparameters"]["c"] << ", sigma2 " << m["hyperparameters"]["sigma2"] << ", N "
            << m["n_samples"] << ", dof " << m["dof"] << '\n'
            << "  fit " << fit << ", gain " << gain << " ml/min, time index " << ti << " s, baseline "
            << m["baseline"]["output"] << " ml/min\n"
            << "  impulse response: peak " << g[peak] << " ml/min/s at lag " << peak + 1 << " s (sd " << sd[peak]
            << "), onset (10 % of peak) at lag " << onset + 1 << " s, most negative " << min_g << "\n"
            << "  share of the gain in lags 1-30 s " << share(1, 30) << ", 31-60 s " << share(31, 60) << ", 61-120 s "
            << share(61, 120) << ", 121-400 s " << share(121, 400) << "\n"
            << "  step response at 30 s " << step[29] << ", 60 s " << step[59] << ", 120 s " << step[119]
            << ", 240 s " << step[239] << ", 400 s " << step[399] << "\n";

  EXPECT_GT(gain, 0.0);
  // Sanity against whippr's mono-exponential fit of the same record (REFERENCE.md): the
  // gain within 20 % of its amplitude, the Time Index within 25 s of its 43.5 s.
  EXPECT_NEAR(gain, 2062.08, 0.2 * 2062.08);
  EXPECT_NEAR(ti, 43.5, 25.0);
  EXPECT_GT(fit, 0.5);
}

TEST(PhysioFit, CompareSetsProcessModelsBesideTheFirOnTheNextPeriod) {
  TempDir dir;
  const std::filesystem::path csv = write_whippr_session(dir);
  ASSERT_FALSE(csv.empty());
  // Estimate on the first transition pair (before 1080 s), validate on the rest (seed 5.2.3).
  const RunResult r = physio({"fit", "--csv", csv.string(), "--input", "work_rate", "--output", "vo2_ml_min", "--compare",
                              "--validate-from", "1080", "--json", (dir / "m.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::cout << r.err;
  const json c = json::parse(read_file(dir / "m.json"))["comparison"];
  EXPECT_EQ(c["estimation"]["t_to_s"], 1079.0);
  EXPECT_EQ(c["validation"]["t_from_s"], 1080.0);
  ASSERT_EQ(c["models"].size(), 4u);
  EXPECT_EQ(c["models"][0]["model"], "fir");
  for (const json& m : c["models"]) {
    EXPECT_GT(m["fit"].get<double>(), 0.75) << m.dump();
    EXPECT_GT(m["fit_validation"].get<double>(), 0.7) << m.dump();
    EXPECT_LT(m["fit_validation"].get<double>(), m["fit"].get<double>()) << "the next period is predicted, not fitted";
    if (m["model"] == "process") {
      EXPECT_EQ(m["status"], "ok") << m.dump();
      // whippr's mono-exponential amplitude on this record: 2062 ml/min (REFERENCE.md).
      EXPECT_NEAR(m["gain"].get<double>(), 2062.0, 0.05 * 2062.0) << m.dump();
    }
  }
  // The first-order model's lag (delay + T) against whippr's TD + tau = 12.0 + 22.7 s.
  const json& p1 = c["models"][1];
  EXPECT_NEAR(p1["delay_s"].get<double>() + p1["time_constants_s"][0].get<double>(), 34.7, 6.0) << p1.dump();

  const RunResult bad = physio({"fit", "--csv", csv.string(), "--input", "work_rate", "--output", "vo2_ml_min",
                                "--validate-from", "5000"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--validate-from"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
}

}  // namespace
}  // namespace physiod::test
