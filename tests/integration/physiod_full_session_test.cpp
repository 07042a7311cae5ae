// A whole simulated stair session on the real physiod (issue 14): physiod --simulate
// --speed K runs its simulated devices and its session clock K times faster than real
// time; the session is started and stopped with the real `physio session` client; the
// daemon writes what its simulators did (--simulate-truth, daemon/simulation_truth.h);
// IMU bus drops for 3 s at 40 % of the session (--simulate-bus-drop); and everything is
// checked from the outside, against that truth: the SQLite file the daemon wrote,
// `physio replay` and `physio fit`.
//
// Release: 12 minutes of protocol and 100 s of its 2-minute recovery at 20 times real
// time (about 45 s of wall time). Under the sanitizers (5 to 10 times slower): a 3-minute session at 5
// times, enough for the rest baseline, its go_up and a climb, not for the live model,
// whose check is left out there.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <iterator>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/raw_http.h"
#include "tests/support/sanitizers.h"
#include "tests/support/sqlite_rows.h"
#include "tests/support/temp_dir.h"
#include "tests/support/watch_client.h"

namespace physiod::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr double kSpeed = kSanitized ? 5.0 : 20.0;
// A re-fit's order, other than the session's models' (fit.h: lags of the 1-s grid), and
// within what the sanitizers' 3-minute session holds (order <= N - 50: 117).
constexpr int kRefitOrder = 100;
// The protocol's 720 s, then the 120-s recovery (issue 14), stopped with `physio session`
// 20 session seconds (1 s of wall time) before the recovery would stop it by itself, so
// that the stop asked is the one stored; 180 s under the sanitizers.
constexpr double kSession_s = kSanitized ? 180.0 : 820.0;
constexpr double kSettle_s = 4.0;  // left out after each true phase change (issue 14)
constexpr double kMassKg = 70.0;
// A watch client joins at 60 % of the session (after the live models' first estimate, in
// release): it must learn at once where the session stands.
constexpr double kLateJoin_s = 0.6 * kSession_s;
// A 3-s bus drop (the simulated IMU bus stuck) at 40 % of the session, on the daemon's
// clock: the driver resets and reconnects, the detector restarts after the gap.
constexpr double kBusDropAt_s = 0.4 * kSession_s, kBusDropFor_s = 3.0;

// The virtual athlete's VO2 kinetics (model/kinetics/virtual_athlete.h: ascent 8.8 MET,
// descent 3.5 MET, 1 MET = 3.5 ml/kg/min; TD 15 s, tau 30 s). Its descent-to-ascent step
// per input unit (code 1 -> 2), per kg as the session's model is (mass known), and the
// time the delayed mono-exponential reaches 75 % of it (the time index, fir.h).
constexpr double kAscentMet = 8.8, kDescentMet = 3.5, kMlPerKgMinPerMet = 3.5, kTd_s = 15.0, kTau_s = 30.0;

struct PlanSegment {
  double start_s, end_s;  // session time
  std::string phase;
};
struct SentBreath {
  double sent_s;      // session time
  double analyser_s;  // the analyser's clock, as printed
  double vo2_ml_min;
};

// What the one session run leaves for the tests below.
struct SessionRun {
  std::unique_ptr<TempDir> dir;
  fs::path db;
  std::string daemon_log;
  double stop_s = 0;  // the stored stop's session time
  std::vector<PlanSegment> plan;
  std::vector<SentBreath> sent;
  std::string state_before_stop;  // the session's state just before the stop
  RawReply grid_download;         // GET /api/v1/sessions/1/session.csv once it stopped
  RawReply models_download;       // GET /api/v1/sessions/1/models
  RawReply vo2_model_download;    // GET /api/v1/sessions/1/models/vo2
  RawReply session_view;          // GET /api/v1/sessions/1 once it stopped (its summary)
  RawReply refit_as_stored;       // ... ?kernel=K&order=N, the stored model's own
  RawReply refit_tc;              // ... ?kernel=tc&order=kRefitOrder
  std::vector<RawReply> refits_at_once;  // two of GET .../models/vco2?kernel=auto sent together
  std::vector<json> late_joiner;  // a watch client's frames before its first "imu", joined at kLateJoin_s
  std::string failure;            // set when the run itself failed
};

SessionRun& the_run() {
  static SessionRun r;
  return r;
}

void run_session() {
  SessionRun& run_state = the_run();
  run_state.dir = std::make_unique<TempDir>();
  run_state.db = run_state.dir->path() / "s.db";
  const fs::path truth = run_state.dir->path() / "truth.ndjson";
  auto fail = [&](std::string why) { run_state.failure = std::move(why); };

  Process daemon({PHYSIOD_BIN, "--simulate", "--speed", std::to_string(kSpeed), "--simulate-truth", truth.string(),
                  "--simulate-bus-drop", std::to_string(kBusDropAt_s) + ":" + std::to_string(kBusDropFor_s), "--db",
                  run_state.db.string(), "--listen", "127.0.0.1:0"});
  std::string url = daemon_url(daemon);
  if (url.empty()) return fail("no URL: " + daemon.output());
  url.pop_back();
  // The devices stream before the session starts, as a coach would check them.
  const json imu = wait_for_device(url, "imu", 20s, [](const json& d) { return d["state"] == "streaming"; });
  const json gas = wait_for_device(url, "gas", 20s, [](const json& d) { return d["state"] == "streaming"; });
  if (imu["state"] != "streaming" || gas["state"] != "streaming") return fail("devices: " + imu.dump() + gas.dump());

  const RunResult start = run({PHYSIO_BIN, "session", "start", "--name", "Ann", "--age", "30", "--mass-kg",
                               std::to_string(kMassKg), "--url", url, "--db", run_state.db.string()});
  if (start.exit_code != 0) return fail("start: " + start.err);
  const auto started = std::chrono::steady_clock::now();
  const auto at = [&](double session_s) {
    return started + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(session_s / kSpeed));
  };
  std::this_thread::sleep_until(at(kLateJoin_s));
  {
    // What was kept for late joiners comes before anything live, so before the first imu frame.
    WatchClient late(port_of(url));
    for (json f = late.read(1)[0]; f.value("class", "") != "imu"; f = late.read(1)[0]) run_state.late_joiner.push_back(f);
    late.close();
  }
  std::this_thread::sleep_until(at(kSession_s));
  run_state.state_before_stop = session_json(run({PHYSIO_BIN, "session", "status", "1", "--url", url, "--db", run_state.db.string()})).value("state", "");
  const RunResult stop = run({PHYSIO_BIN, "session", "stop", "1", "--url", url, "--db", run_state.db.string()});
  if (stop.exit_code != 0) return fail("stop: " + stop.err);
  // Stopped in the store once the whole-session models are in (they come before the state).
  const json s = wait_for_session(url, run_state.db, 1, 60s, [](const json& j) { return j["state"] == "stopped"; });
  if (s["state"] != "stopped") return fail("never stopped: " + s.dump());
  {
    std::ifstream token_file(run_state.dir->path() / "token");
    std::string token;
    std::getline(token_file, token);
    const auto get = [&](const std::string& target) {
      return raw_exchange(port_of(url), request_bytes("GET", target, "Bearer " + token), 10s);
    };
    run_state.grid_download = get("/api/v1/sessions/1/session.csv");
    run_state.models_download = get("/api/v1/sessions/1/models");
    run_state.vo2_model_download = get("/api/v1/sessions/1/models/vo2");
    run_state.session_view = get("/api/v1/sessions/1");
    // Re-fits (issue 15): with the stored model's own kernel and order, with others, and
    // two at once.
    const json models = json::parse(run_state.models_download.body, nullptr, false);
    if (models.is_object())
      for (const json& m : models["models"])
        if (m["output"] == "vo2")
          run_state.refit_as_stored =
              get("/api/v1/sessions/1/models/vo2?kernel=" + m["options"]["kernel"].get<std::string>() +
                  "&order=" + std::to_string(m["options"]["order"].get<int>()));
    run_state.refit_tc = get("/api/v1/sessions/1/models/vo2?kernel=tc&order=" + std::to_string(kRefitOrder));
    std::vector<std::future<RawReply>> at_once;
    for (int i = 0; i < 2; ++i)
      at_once.push_back(std::async(std::launch::async, get, std::string("/api/v1/sessions/1/models/vco2?kernel=auto")));
    for (auto& f : at_once) run_state.refits_at_once.push_back(f.get());
  }
  daemon.signal(SIGTERM);
  daemon.wait(10s);
  run_state.daemon_log = daemon.output();

  // The truth, on the session clock: the start event stores the daemon's clock at t_s = 0.
  const std::vector<std::string> start_event = query(
      run_state.db, "SELECT json_extract(payload_json, '$.clock_ns') FROM events WHERE session_id = 1 AND class = 'session' "
                    "AND json_extract(payload_json, '$.state') = 'running'");
  if (start_event.empty() || start_event[0].empty()) return fail("no clock_ns in the start event");
  const long long t0_ns = std::stoll(start_event[0]);
  const std::vector<std::string> stop_event = query(
      run_state.db, "SELECT t_s FROM events WHERE session_id = 1 AND class = 'session' AND "
                    "json_extract(payload_json, '$.state') = 'stopped'");
  if (stop_event.empty()) return fail("no stop event");
  run_state.stop_s = std::stod(stop_event[0]);
  std::ifstream in(truth);
  for (std::string line; std::getline(in, line);) {
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded()) return fail("truth line is not JSON: " + line);
    const auto session_s = [t0_ns](long long ns) { return static_cast<double>(ns - t0_ns) * 1e-9; };
    if (j["class"] == "plan")
      run_state.plan.push_back({session_s(j["start_ns"]), session_s(j["end_ns"]), j["phase"]});
    else if (j["class"] == "breath" && j["vo2_ml_min"].is_number())
      run_state.sent.push_back({session_s(j["sent_ns"]), j["t_s"], j["vo2_ml_min"]});
  }
  if (run_state.plan.empty() || run_state.sent.empty()) return fail("empty truth");
}

const SessionRun& r() { return the_run(); }

// The athlete's true phase at session time t: the plan segment holding t.
std::string true_phase(const std::vector<PlanSegment>& plan, double t) {
  auto it = std::upper_bound(plan.begin(), plan.end(), t, [](double v, const PlanSegment& s) { return v < s.start_s; });
  return it == plan.begin() ? plan.front().phase : std::prev(it)->phase;
}

// The spans the detector had no samples in, from its stored IMU gap events ("gap of X s"
// at the first sample after it): [t - X, t]. The bus drop's, and any a starved machine
// adds (at 20 times real time the FIFO holds 75 ms of wall time).
std::vector<std::pair<double, double>> blind_spans() {
  std::vector<std::pair<double, double>> out;
  for (const auto& g : query_rows(r().db, "SELECT t_s, json_extract(payload_json, '$.message') FROM events WHERE "
                                          "session_id = 1 AND class = 'device' AND payload_json LIKE '%gap of%'")) {
    const double t = std::stod(g[0]);
    const std::size_t at = g[1].find("gap of ");
    out.emplace_back(t - std::stod(g[1].substr(at + 7)), t);
  }
  return out;
}

// The detector's phase against the athlete's true one every 0.1 s, leaving out the 4 s
// after each true change (the settling time) and, as after a change, each span
// without samples and the 4 s after it: a detector restarting its stance search after a
// bus drop is a new start, and what it could not see is not its error.
void ThePhaseAgreesWithTheAthleteAtLeast98PercentOfTheTime() {
  // The detector's phase over time: its stored changes (rest before the first).
  const auto changes = query_rows(r().db, "SELECT t_s, json_extract(payload_json, '$.phase') FROM events "
                                          "WHERE session_id = 1 AND class = 'phase' ORDER BY seq");
  ASSERT_GT(changes.size(), 2u);
  // The athlete's true changes, for the settling time left out after each.
  std::vector<double> true_changes;
  for (std::size_t i = 1; i < r().plan.size(); ++i)
    if (r().plan[i].phase != r().plan[i - 1].phase) true_changes.push_back(r().plan[i].start_s);
  const std::vector<std::pair<double, double>> blind = blind_spans();
  int agree = 0, total = 0, unseen = 0;
  std::size_t next_change = 0;
  std::string detected = "rest";
  for (double t = 0.0; t < r().stop_s; t += 0.1) {
    while (next_change < changes.size() && std::stod(changes[next_change][0]) <= t) detected = changes[next_change++][1];
    const auto after = std::upper_bound(true_changes.begin(), true_changes.end(), t);
    if (after != true_changes.begin() && t - *std::prev(after) < kSettle_s) continue;
    if (std::any_of(blind.begin(), blind.end(),
                    [t](const auto& b) { return t >= b.first && t < b.second + kSettle_s; })) {
      ++unseen;
      continue;
    }
    ++total;
    agree += detected == true_phase(r().plan, t);
  }
  const double agreement = static_cast<double>(agree) / total;
  std::printf("[ measured ] %.0f s at %.0fx: phase agreement %.2f %% (%d of %d points; %d points in or just after %zu "
              "spans without samples left out), %zu detected changes, %zu true\n",
              r().stop_s, kSpeed, 100.0 * agreement, agree, total, unseen, blind.size(), changes.size(),
              true_changes.size());
  EXPECT_GE(agreement, 0.98);
}

void TheCuesAlternateAndTheAthleteFollowsThem() {
  const auto rows = query_rows(r().db, "SELECT t_s, json_extract(payload_json, '$.event'), json_extract(payload_json, '$.cue') "
                                       "FROM events WHERE session_id = 1 AND class = 'cue' ORDER BY seq");
  std::vector<std::string> cues;
  std::vector<double> cue_t;
  int followed = 0, not_followed = 0, ended = 0;
  for (const auto& row : rows) {
    if (row[1] == "cue") {
      cues.push_back(row[2]);
      cue_t.push_back(std::stod(row[0]));
    }
    followed += row[1] == "cue_followed";
    if (row[1] == "cue_not_followed") {
      ++not_followed;
      std::printf("[ measured ] cue_not_followed at %s s (%s)\n", row[0].c_str(), row[2].c_str());
    }
    ended += row[1] == "session_ended";
  }
  // The rest baseline's go_up first, 150 s in (controller.h), then go_down / go_up in turn.
  ASSERT_FALSE(cues.empty());
  EXPECT_EQ(cues.front(), "go_up");
  EXPECT_DOUBLE_EQ(cue_t.front(), 150.0);
  for (std::size_t i = 1; i < cues.size(); ++i) EXPECT_NE(cues[i], cues[i - 1]) << "cue " << i << " at " << cue_t[i];
  for (const std::string& c : cues) EXPECT_TRUE(c == "go_up" || c == "go_down") << c;
  // The obeying athlete follows every cue (the last may be cut by the session's end);
  // cue_not_followed (20 s without the cued phase) may come before a late following.
  EXPECT_GE(followed, static_cast<int>(cues.size()) - 1);
  EXPECT_LE(not_followed, 1);
  if (!kSanitized) {
    EXPECT_GE(cues.size(), 6u) << "a 12-minute session of 60-80 % HRmax alternates several times";
    EXPECT_EQ(ended, 1);
    EXPECT_EQ(r().state_before_stop, "recovering") << "after the protocol's 12 minutes";
  }
  std::printf("[ measured ] %zu cues, %d followed, %d not followed\n", cues.size(), followed, not_followed);
}

void EveryBreathTheAnalyserSentIsStored() {
  const auto stored = query_rows(r().db, "SELECT analyser_t_s, vo2_ml_min FROM breaths WHERE session_id = 1 ORDER BY seq");
  ASSERT_GT(stored.size(), 20u);
  // The breaths sent while the session ran (1 s of margin at each end for the ones in
  // flight at the start and the stop) are all stored, with the same values.
  std::vector<std::pair<double, double>> sent, kept;
  for (const SentBreath& b : r().sent)
    if (b.sent_s > 1.0 && b.sent_s < r().stop_s - 1.0) sent.emplace_back(b.analyser_s, b.vo2_ml_min);
  for (const auto& row : stored) kept.emplace_back(std::stod(row[0]), row[1].empty() ? NAN : std::stod(row[1]));
  const double first = sent.front().first, last = sent.back().first;
  std::vector<std::pair<double, double>> kept_in;
  for (const auto& k : kept)
    if (k.first >= first && k.first <= last) kept_in.push_back(k);
  ASSERT_EQ(kept_in.size(), sent.size());
  double sum_sent = 0, sum_kept = 0;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(kept_in[i].first, sent[i].first) << i;
    sum_sent += sent[i].second;
    sum_kept += kept_in[i].second;
  }
  EXPECT_EQ(sum_kept, sum_sent);
  std::printf("[ measured ] %zu breaths sent in the session, %zu stored in all; VO2 sums %.1f and %.1f ml/min\n", sent.size(),
              stored.size(), sum_sent, sum_kept);
}

// The live VO2 model at the session's end (its last snapshot, 95 s into the recovery)
// against the virtual athlete's own descent-to-ascent step (18.55 ml/kg/min per unit,
// 56.6 s). The live model class is the input map of model/identification/live.h (the
// rest's place on the exercise levels' line estimated), unbiased where the linear class
// was 36 to 41 % low; the whole-session model is the linear FIR of physio fit, printed
// beside it. The 10 % and 15 % are asserted on the deterministic sessions
// (live_identification_test.cpp, session_run_test.cpp); this run is on wall time at 20
// times, so its breaths and phases differ run to run, and its live gain with them:
// measured +18.4 %, +6.0 % and, once in five runs of 2026-12-18, +38.8 % (the whole-
// session linear fit that run -33.5 %): the spread of the estimator on a wall-clock
// run (issue 14 keeps it open). Asserted here what holds whatever the run: the live gain
// within 50 % of the athlete's step (a wrong model class, unit or sign is off by more:
// the linear class was 36 to 41 % low on the deterministic sessions, a per-minute or
// per-kg slip is 60 times or 60 %), and the time index within 25 %.
void TheLiveVo2ModelEndsAtTheAthletesOwnStep() {
  if (kSanitized) return;  // a 3-minute session ends before the live model tracks
  const auto last = query(r().db, "SELECT json FROM model_snapshots WHERE session_id = 1 AND output = 'vo2' "
                                  "ORDER BY seq DESC LIMIT 1");
  const auto whole = query(r().db, "SELECT json FROM models WHERE session_id = 1 AND output = 'vo2' AND "
                                   "kind = 'whole_session'");
  ASSERT_FALSE(last.empty());
  ASSERT_FALSE(whole.empty());
  const json snap = json::parse(last[0]);
  const json& m = snap["model"];
  const json batch = json::parse(whole[0]);
  EXPECT_EQ(m["output"], "vo2_ml_min_kg");
  EXPECT_EQ(snap["state"], "tracking");
  EXPECT_GT(snap["t_s"].get<double>(), 790.0) << "the last snapshot comes in the recovery";
  const double gain = (kAscentMet - kDescentMet) * kMlPerKgMinPerMet;  // ml/kg/min per unit
  const double time_index = kTd_s + kTau_s * std::log(4.0);
  std::printf("[ measured ] live VO2 at %.0f s: gain %.2f ml/kg/min per unit (athlete's step %.2f, %+.1f %%; whole "
              "session, linear, %.2f), time index %.1f s (%.1f, %+.1f %%; whole session %.1f), input offset %.3f\n",
              snap["t_s"].get<double>(), m["gain"].get<double>(), gain, 100.0 * (m["gain"].get<double>() / gain - 1.0),
              batch["gain"].get<double>(), m["time_index_s"].get<double>(), time_index,
              100.0 * (m["time_index_s"].get<double>() / time_index - 1.0), batch["time_index_s"].get<double>(),
              m["baseline"].value("input_offset", 0.0));
  EXPECT_NEAR(m["gain"].get<double>(), gain, 0.5 * gain);
  EXPECT_NEAR(m["time_index_s"].get<double>(), time_index, 0.25 * time_index);
  EXPECT_TRUE(m["baseline"].contains("input_offset")) << "the live model carries its input map";
}

// The grid is also the REST download (GET .../session.csv), byte for byte what the replay
// recomputes; physio fit runs on the download.
void TheWholeSessionModelsArePhysioFitOnTheExportedCsv() {
  const fs::path replayed = r().dir->path() / "replayed.csv", csv = r().dir->path() / "session.csv";
  RunResult rr = run({PHYSIO_BIN, "replay", "--db", r().db.string(), "--session", "1", "--csv", replayed.string()});
  ASSERT_EQ(rr.exit_code, 0) << rr.out << rr.err;
  ASSERT_EQ(r().grid_download.status, 200) << r().grid_download.body;
  {
    std::ifstream in(replayed, std::ios::binary);
    const std::string recomputed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(r().grid_download.body, recomputed) << "the stored grid is the one a replay computes";
    std::ofstream(csv, std::ios::binary) << r().grid_download.body;
  }
  const auto models = query_rows(r().db, "SELECT output, json, options_json FROM models WHERE session_id = 1 AND "
                                         "kind = 'whole_session' ORDER BY seq");
  ASSERT_EQ(models.size(), 2u);
  for (const auto& row : models) {
    const json stored = json::parse(row[1]);
    const json options = json::parse(row[2]);
    // The recorded options, as physio fit's flags (fit --help: --baseline-samples, ...).
    std::vector<std::string> argv{PHYSIO_BIN, "fit", "--csv", csv.string()};
    for (const auto& [key, value] : options.items()) {
      std::string flag = "--" + key;
      std::replace(flag.begin(), flag.end(), '_', '-');
      argv.push_back(flag);
      argv.push_back(value.is_string() ? value.get<std::string>() : value.dump());
    }
    const fs::path out = r().dir->path() / (row[0] + ".json");
    argv.insert(argv.end(), {"--json", out.string()});
    rr = run(argv);
    ASSERT_EQ(rr.exit_code, 0) << rr.err;
    std::ifstream in(out);
    const json fit = json::parse(in, nullptr, false);
    ASSERT_FALSE(fit.is_discarded());
    const auto close = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
    for (const char* k : {"gain", "time_index_s", "noise_variance"})
      EXPECT_TRUE(close(fit[k].get<double>(), stored[k].get<double>())) << row[0] << " " << k << ": " << fit[k] << " vs "
                                                                        << stored[k];
    // The REST export of the models is the stored one, and physio predict reads it.
    if (row[0] == "vo2") {
      ASSERT_EQ(r().vo2_model_download.status, 200) << r().vo2_model_download.body;
      EXPECT_EQ(json::parse(r().vo2_model_download.body), stored);
      const fs::path model = r().dir->path() / "vo2-download.json";
      std::ofstream(model) << r().vo2_model_download.body;
      const RunResult predicted = run({PHYSIO_BIN, "predict", "--model", model.string(), "--csv", csv.string(),
                                       "--output", "vo2_ml_min_kg"});
      EXPECT_EQ(predicted.exit_code, 0) << predicted.err;
      EXPECT_NE(predicted.err.find("fit"), std::string::npos) << predicted.err;
    }
    ASSERT_EQ(r().models_download.status, 200);
    const json listed = json::parse(r().models_download.body);
    const auto same = std::find_if(listed["models"].begin(), listed["models"].end(),
                                   [&](const json& m) { return m["output"] == row[0]; });
    ASSERT_NE(same, listed["models"].end()) << r().models_download.body.substr(0, 500);
    EXPECT_EQ((*same)["model"], stored);
    EXPECT_EQ((*same)["options"], options);
    ASSERT_EQ(fit["impulse_response"].size(), stored["impulse_response"].size());
    for (std::size_t i = 0; i < fit["impulse_response"].size(); ++i)
      ASSERT_TRUE(close(fit["impulse_response"][i].get<double>(), stored["impulse_response"][i].get<double>()))
          << row[0] << " g" << i;
  }
}

// A model fitted again on request (GET .../models/{output}?kernel&order): with the stored
// model's own options it is that model exactly; with another kernel and order it is what
// physio fit makes of the session.csv with them; a second re-fit while one runs is 429.
void TheModelsAreFittedAgainOnRequest() {
  ASSERT_EQ(r().refit_as_stored.status, 200) << r().refit_as_stored.body;
  EXPECT_EQ(json::parse(r().refit_as_stored.body), json::parse(r().vo2_model_download.body));
  ASSERT_EQ(r().refit_tc.status, 200) << r().refit_tc.body;
  const json tc = json::parse(r().refit_tc.body);
  EXPECT_EQ(tc["kernel"], "tc");
  EXPECT_EQ(tc["order"], kRefitOrder);
  const auto options = query(r().db, "SELECT options_json FROM models WHERE session_id = 1 AND output = 'vo2' AND "
                                     "kind = 'whole_session'");
  ASSERT_EQ(options.size(), 1u);
  const fs::path csv = r().dir->path() / "refit-session.csv", out = r().dir->path() / "refit-tc.json";
  std::ofstream(csv, std::ios::binary) << r().grid_download.body;
  std::vector<std::string> argv{PHYSIO_BIN, "fit", "--csv", csv.string()};
  const json stored_options = json::parse(options[0]);
  for (const auto& [key, value] : stored_options.items()) {
    std::string flag = "--" + key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    argv.push_back(flag);
    argv.push_back(key == "kernel" ? std::string("tc") : key == "order" ? std::to_string(kRefitOrder)
                   : value.is_string()                 ? value.get<std::string>()
                                                       : value.dump());
  }
  argv.insert(argv.end(), {"--json", out.string()});
  const RunResult rr = run(argv);
  ASSERT_EQ(rr.exit_code, 0) << rr.err;
  std::ifstream in(out);
  const json fit = json::parse(in);
  EXPECT_EQ(fit["impulse_response"], tc["impulse_response"]);
  EXPECT_EQ(fit["hyperparameters"], tc["hyperparameters"]);
  std::multiset<int> statuses;
  for (const RawReply& x : r().refits_at_once) statuses.insert(x.status);
  EXPECT_EQ(statuses, (std::multiset<int>{200, 429})) << "one re-fit at a time";
  for (const RawReply& x : r().refits_at_once)
    if (x.status == 429) {
      EXPECT_NE(x.headers.find("Retry-After: 10"), std::string::npos) << x.headers;
    }
}

// The session's summary (GET /api/v1/sessions/{id}) against the stored rows it sums: its
// duration the stop's time, the cues and periods the protocol's events, the time in zone
// the breaths' (every second after the first breath with HR in one of the three), and the
// bus drop among the device problems.
void TheSummarySaysHowTheSessionWent() {
  ASSERT_EQ(r().session_view.status, 200) << r().session_view.body;
  const json m = json::parse(r().session_view.body)["summary"];
  EXPECT_NEAR(m["duration_s"].get<double>(), r().stop_s, 1e-9);
  const auto count = [](const std::string& sql) { return std::stoi(query(r().db, sql).at(0)); };
  EXPECT_EQ(m["cues"]["given"], count("SELECT COUNT(*) FROM events WHERE session_id = 1 AND class = 'cue' AND "
                                      "json_extract(payload_json, '$.event') = 'cue'"));

  EXPECT_EQ(m["cues"]["followed"], count("SELECT COUNT(*) FROM events WHERE session_id = 1 AND class = 'cue' AND "
                                         "json_extract(payload_json, '$.event') = 'cue_followed'"));
  const double below = m["time_in_zone_s"]["below"], in = m["time_in_zone_s"]["in"], above = m["time_in_zone_s"]["above"];
  const auto span = query_rows(r().db, "SELECT MIN(t_s), MAX(t_s) FROM breaths WHERE session_id = 1 AND hr_bpm IS NOT NULL");
  EXPECT_NEAR(below + in + above, std::stod(span.at(0)[1]) - std::stod(span.at(0)[0]), 1.0);
  EXPECT_GT(below, 60.0) << "the rest baseline";
  // The whole protocol (the sanitizers' 3-minute session ends in the baseline's cue):
  // cues, periods, and the heart rate in and above the zone between the baseline and the
  // recovery.
  if (!kSanitized) {
    EXPECT_GE(m["cues"]["given"].get<int>(), 2);
    EXPECT_GE(m["periods"].get<int>(), 1);
    EXPECT_GT(in, 60.0);
    EXPECT_GT(above, 0.0);
  }
  EXPECT_EQ(m["device_problems"]["count"], count("SELECT COUNT(*) FROM events WHERE session_id = 1 AND class = 'device'"));
  EXPECT_GE(m["device_problems"]["count"].get<int>(), 2) << "the bus drop: a reconnection and a gap";
  std::printf("[ measured ] summary: %.1f s, %d periods, cues %d given %d followed, zone below/in/above %.0f/%.0f/%.0f s, "
              "%d device problems\n",
              m["duration_s"].get<double>(), m["periods"].get<int>(), m["cues"]["given"].get<int>(),
              m["cues"]["followed"].get<int>(), below, in, above, m["device_problems"]["count"].get<int>());
}

// The bus drop is in the stored session: the driver's reconnection and the gap the
// detector restarted at, as IMU events; and the analyser's artefacts (coughs, swallows:
// model/kinetics/virtual_athlete.h) as breaths the live cleaning flagged.
void TheBusDropAndTheOutliersAreInTheStoredSession() {
  const auto gaps = query_rows(r().db, "SELECT t_s, json_extract(payload_json, '$.message') FROM events WHERE "
                                       "session_id = 1 AND class = 'device' AND payload_json LIKE '%gap of%'");
  // The drop's own gap (the session starts a second or two after the daemon's clock).
  const auto drop = std::find_if(gaps.begin(), gaps.end(), [](const std::vector<std::string>& g) {
    const double t = std::stod(g[0]);
    return t > kBusDropAt_s - 5.0 && t < kBusDropAt_s + kBusDropFor_s + 10.0;
  });
  ASSERT_NE(drop, gaps.end()) << gaps.size() << " gap events, none after the drop at " << kBusDropAt_s << " s";
  const auto reconnecting = query(r().db, "SELECT COUNT(*) FROM events WHERE session_id = 1 AND class = 'device' AND "
                                          "json_extract(payload_json, '$.state') = 'reconnecting'");
  EXPECT_GE(std::stoi(reconnecting.at(0)), 1);
  const auto outliers = query(r().db, "SELECT COUNT(*) FROM breaths WHERE session_id = 1 AND verdict = 'outlier'");
  EXPECT_GE(std::stoi(outliers.at(0)), 1);
  std::printf("[ measured ] bus drop: %s at %s s; %zu gap events in all; %s outlier breaths\n", (*drop)[1].c_str(),
              (*drop)[0].c_str(), gaps.size(), outliers.at(0).c_str());
}

void TheStoredSessionReplaysIdentically() {
  const RunResult rr = run({PHYSIO_BIN, "replay", "--db", r().db.string(), "--session", "1"});
  EXPECT_EQ(rr.exit_code, 0) << rr.out << rr.err;
  EXPECT_NE(rr.out.find(": identical"), std::string::npos) << rr.out;
  EXPECT_EQ(query(r().db, "PRAGMA integrity_check"), (std::vector<std::string>{"ok"}));
}

// One session, several checks: a session costs 45 s of wall time, so it runs once and
// each check says its name when it fails.
TEST(PhysiodFullSession, TwelveMinutesAtSpeedAgainstTheSimulatorsTruth) {
  run_session();
  ASSERT_TRUE(r().failure.empty()) << r().failure << "\n" << r().daemon_log;
  {
    SCOPED_TRACE("ThePhaseAgreesWithTheAthleteAtLeast98PercentOfTheTime");
    ThePhaseAgreesWithTheAthleteAtLeast98PercentOfTheTime();
  }
  {
    SCOPED_TRACE("TheCuesAlternateAndTheAthleteFollowsThem");
    TheCuesAlternateAndTheAthleteFollowsThem();
  }
  {
    SCOPED_TRACE("EveryBreathTheAnalyserSentIsStored");
    EveryBreathTheAnalyserSentIsStored();
  }
  {
    SCOPED_TRACE("TheLiveVo2ModelEndsAtTheAthletesOwnStep");
    TheLiveVo2ModelEndsAtTheAthletesOwnStep();
  }
  {
    SCOPED_TRACE("TheWholeSessionModelsArePhysioFitOnTheExportedCsv");
    TheWholeSessionModelsArePhysioFitOnTheExportedCsv();
  }
  {
    SCOPED_TRACE("TheSummarySaysHowTheSessionWent");
    TheSummarySaysHowTheSessionWent();
  }
  {
    SCOPED_TRACE("TheModelsAreFittedAgainOnRequest");
    TheModelsAreFittedAgainOnRequest();
  }
  {
    SCOPED_TRACE("TheBusDropAndTheOutliersAreInTheStoredSession");
    TheBusDropAndTheOutliersAreInTheStoredSession();
  }
  {
    SCOPED_TRACE("TheStoredSessionReplaysIdentically");
    TheStoredSessionReplaysIdentically();
  }
}

// A late joiner (issue 15's watch protocol) gets at once, after the version frame, each
// device's status and where the session stands: the session running, the phase, the zone
// (with the heart rate), the last breath, and in release (the session long enough) the
// last cue given and the latest live model of each output.
TEST(PhysiodFullSession, ALateJoinerOfTheWatchLearnsWhereTheSessionStandsAtOnce) {
  ASSERT_TRUE(r().failure.empty()) << r().failure;
  const std::vector<json>& frames = r().late_joiner;
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames[0]["class"], "version");
  std::map<std::string, std::vector<json>> by_class;
  for (const json& f : frames) by_class[f.value("class", "")].push_back(f);
  ASSERT_EQ(by_class["status"].size(), 2u);
  ASSERT_FALSE(by_class["session"].empty());
  EXPECT_EQ(by_class["session"][0]["id"], 1);
  EXPECT_EQ(by_class["session"][0]["state"], "running");
  EXPECT_FALSE(by_class["phase"].empty());
  ASSERT_FALSE(by_class["zone"].empty());
  EXPECT_TRUE(by_class["zone"][0]["hr_bpm"].is_number()) << by_class["zone"][0].dump();
  EXPECT_FALSE(by_class["breath"].empty());
  if (!kSanitized) {
    ASSERT_FALSE(by_class["cue"].empty());
    EXPECT_FALSE(by_class["cue"][0]["cue"].is_null()) << "the last cue given, not a later event";
    std::set<std::string> outputs;
    for (const json& m : by_class["model"]) outputs.insert(m.value("output", ""));
    EXPECT_EQ(outputs, (std::set<std::string>{"vo2_ml_min_kg", "vco2_ml_min_kg"}));
  }
  std::printf("[ measured ] late joiner at %.0f s: %zu frames before the first imu frame\n", kLateJoin_s, frames.size());
}

}  // namespace
}  // namespace physiod::test
