// A whole stair session through the session's stages (daemon/session/session_stages.h),
// closed loop and on simulated time alone: the simulated athlete (daemon/simulated_athlete.h)
// wears the ICM-20948 model read by the real driver (tests/support/simulated_imu.h) and
// breathes through the virtual athlete of physiod --simulate (VO2max 38 ml/kg/min, HR at
// rest 70 bpm, age 30); the stages' cues go back to the athlete at their session time.
// Checked against the simulators' truth: the phase, the cues alternating and followed,
// the periods, every breath through, the live models tracking by minute 5, the live VO2
// model at the session's end on the athlete's own descent-to-ascent step, and the
// whole-session models equal to `physio fit` on the session's grid CSV.
// Seeds: the athlete's reactions 5, its ankle 20240611 (SimulatedAthleteOptions), the
// virtual athlete 1 (AthleteOptions).
// Under AddressSanitizer the session is 4 minutes (the sanitize preset's budget) and the
// protocol's figures are not asserted (its first cue may come after it).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "daemon/session/fan_out_sink.h"
#include "daemon/session/session_stages.h"
#include "daemon/simulated_athlete.h"
#include "model/kinetics/virtual_athlete.h"
#include "tests/support/process.h"
#include "tests/support/sanitizers.h"
#include "tests/support/simulated_imu.h"
#include "tests/support/temp_dir.h"

namespace physiod::daemon::session {
namespace {

// The protocol's 12 minutes and its 2 minutes of recovery (the session stops by itself at
// 840 s; the test's stop then finds no session); 4 minutes under the sanitizers.
constexpr bool kFullSession = !test::kSanitized;
constexpr double kSession_s = kFullSession ? 839.0 : 240.0;
constexpr std::int64_t kStep_ns = 10'000'000;  // the loop's step: 10 ms
constexpr double kSettle_s = 4.0;              // left out after each true change (issue 14)
constexpr double kAgeYears = 30.0;

class Recorder final : public PipelineSink {
 public:
  explicit Recorder(SimulatedAthlete& athlete) : athlete_(athlete) {}
  void imu_sample(double, const drivers::imu::ImuSample&, const drivers::imu::ImuSample&) override {}
  void stride(const phase::StrideEvent&) override {}
  void phase_change(const phase::PhaseChange& c) override { changes.push_back(c); }
  void breath(double, const signal::BreathRecord&, const BreathCleaning&) override { ++breaths; }
  void device_status(double, const DeviceStatusInput&) override {}
  void protocol_event(const protocol::ProtocolEvent& e) override {
    events.push_back(e);
    if (e.kind == protocol::EventKind::cue) athlete_.cue_at(e.cue, e.t_s);  // the athlete hears it
  }
  void zone(const ZoneReport&) override {}
  void model_snapshot(const LiveSnapshot& s) override { snapshots.push_back(s); }
  void session_started(std::int64_t, std::int64_t, double) override {}
  void session_stopped(std::int64_t, double, const std::string&, const SessionResults& r) override { results = r; }
  void session_resumed(const ResumedSession&) override {}
  void marker(double, const std::string&) override {}

  std::vector<protocol::ProtocolEvent> of(protocol::EventKind k) const {
    std::vector<protocol::ProtocolEvent> out;
    for (const auto& e : events)
      if (e.kind == k) out.push_back(e);
    return out;
  }

  std::vector<phase::PhaseChange> changes;
  std::vector<protocol::ProtocolEvent> events;
  std::vector<LiveSnapshot> snapshots;
  SessionResults results;
  long breaths = 0;

 private:
  SimulatedAthlete& athlete_;
};

MergedInput at_ns(std::int64_t t_ns, MergedInput::Item item) { return {t_ns, std::move(item)}; }

TEST(SessionRun, AClosedLoopSessionOnTheSimulators) {
  auto athlete = std::make_shared<SimulatedAthlete>();
  test::SimulatedImu chip([athlete](double t_s) { return athlete->motion_at(t_s); });
  kinetics::AthleteOptions ao;
  ao.age_years = kAgeYears;
  ao.vo2max_ml_kg_min = 38.0;
  ao.hr_rest_bpm = 70.0;
  kinetics::VirtualAthlete breather(ao);
  std::ostringstream log_text;
  Logger log(log_text, LogLevel::info);
  Recorder sink(*athlete);
  std::optional<SessionStages> stages;

  SessionControl start{SessionControl::Kind::start, 1, 0, "", {}};
  start.protocol.age_years = kAgeYears;
  start.protocol.hr_max_bpm = protocol::hr_max_bpm_for_age(kAgeYears);
  start.software = "physiod test";
  long sent = 0;
  std::size_t fed = 0;
  int agree = 0, total = 0;
  double last_true_change_s = 0.0;
  ExercisePhase last_truth = ExercisePhase::rest;
  for (std::int64_t now = 0; now <= static_cast<std::int64_t>(kSession_s * 1e9); now += kStep_ns) {
    const double t_s = static_cast<double>(now) * 1e-9;
    chip.step(now);
    if (!stages && chip.driver->odr_hz() > 0.0) {
      stages.emplace(chip.driver->odr_hz(), 0, sink, log);
      stages->process(at_ns(now, start));
    }
    if (!stages) continue;
    for (; fed < chip.samples.size(); ++fed) stages->process(at_ns(chip.samples[fed].t_ns, chip.samples[fed]));
    for (signal::BreathRecord& b : breather.advance_to(t_s, phase_of(athlete->activity_at(t_s)))) {
      b.received_ns = now;
      ++sent;
      stages->process(at_ns(now, std::move(b)));
    }
    // Phase agreement on a 0.1-s grid, leaving out kSettle_s after each true change.
    if (now % (10 * kStep_ns) != 0) continue;
    const ExercisePhase truth = athlete->phase_at(t_s);
    if (truth != last_truth) {
      last_truth = truth;
      last_true_change_s = t_s;
    }
    const StagesStatus st = stages->status();
    if (t_s - last_true_change_s < kSettle_s || !st.phase) continue;
    ++total;
    agree += *st.phase == truth;
  }
  ASSERT_TRUE(stages);
  const double t_stop_s = kSession_s;
  stages->process(at_ns(static_cast<std::int64_t>(t_stop_s * 1e9) + 1, SessionControl{SessionControl::Kind::stop, 1, 0, "x", {}}));

  const double agreement = static_cast<double>(agree) / total;
  const auto cues = sink.of(protocol::EventKind::cue);
  const auto followed = sink.of(protocol::EventKind::cue_followed);
  const auto not_followed = sink.of(protocol::EventKind::cue_not_followed);
  const auto periods = sink.of(protocol::EventKind::period_completed);
  std::printf("[ measured ] %.0f s closed loop: phase agreement %.2f %% (%d of %d points), %zu phase changes, %zu cues, "
              "%zu followed, %zu not followed, %zu periods, %ld breaths, %zu snapshots\n",
              kSession_s, 100.0 * agreement, agree, total, sink.changes.size(), cues.size(), followed.size(),
              not_followed.size(), periods.size(), sink.breaths, sink.snapshots.size());
  EXPECT_GE(agreement, 0.98);
  EXPECT_EQ(sink.breaths, sent);  // every breath the analyser sent went through the stages
  if (kFullSession) {
    // The cues alternate (go_up, go_down, ...; a stop only above 90 % HRmax, which this
    // athlete does not reach), and the obeying athlete follows every one but, perhaps,
    // one given too close to the protocol's end.
    ASSERT_GE(cues.size(), 4u) << log_text.str();
    for (std::size_t i = 0; i < cues.size(); ++i) {
      EXPECT_NE(cues[i].cue, protocol::Cue::stop) << i;
      if (i > 0) {
        EXPECT_NE(cues[i].cue, cues[i - 1].cue) << i;
      }
    }
    EXPECT_GE(followed.size() + 1, cues.size());
    EXPECT_LE(not_followed.size(), 1u);
    EXPECT_GE(periods.size(), 2u);
    EXPECT_EQ(sink.of(protocol::EventKind::session_ended).size(), 1u);
    // The live models track before minute 5.
    ASSERT_FALSE(sink.snapshots.empty());
    EXPECT_LT(sink.snapshots.front().t_s, 300.0);
    // The live VO2 model at the session's end (the last snapshot, after the recovery)
    // against the virtual athlete's own descent-to-ascent step (virtual_athlete.h): one
    // input unit (code 1 -> 2) is (8.8 - 3.5) MET x 3.5 ml/kg/min x 70 kg (the session has
    // no mass, so the model is in ml/min); the mono-exponential with delay reaches 75 % at
    // TD + tau ln 4 (15 s, 30 s). Issue 14: within 10 % and 15 %. Measured with the
    // virtual athlete's seeds 1 to 8 (seed 1 here): gain -13.4 % to +1.4 %, time index
    // -18.7 % to +7.8 %; seed 4 alone is outside (-13.4 %, -18.7 %: the gain and the
    // tail trade off on 14 minutes of noisy breaths; the README has the figures).
    const auto ended = sink.of(protocol::EventKind::session_ended);
    ASSERT_EQ(ended.size(), 1u);
    const LiveSnapshot* vo2 = nullptr;
    for (const LiveSnapshot& snap : sink.snapshots)
      if (snap.output == LiveOutput::vo2) vo2 = &snap;
    ASSERT_NE(vo2, nullptr);
    EXPECT_EQ(vo2->column, "vo2_ml_min");
    EXPECT_GT(vo2->t_s, ended.front().t_s + 100.0) << "the last snapshot comes after the recovery";
    const double step_gain = (8.8 - 3.5) * 3.5 * 70.0, time_index = 15.0 + 30.0 * std::log(4.0);
    std::printf("[ measured ] live VO2 model at %.0f s: gain %.1f ml/min per unit (athlete %.1f, %+.1f %%), time index "
                "%.1f s (%.1f, %+.1f %%), input offset %.3f\n",
                vo2->t_s, vo2->model.gain, step_gain, 100.0 * (vo2->model.gain / step_gain - 1.0),
                vo2->model.time_index_s, time_index, 100.0 * (vo2->model.time_index_s / time_index - 1.0),
                vo2->model.input_offset);
    EXPECT_NEAR(vo2->model.gain, step_gain, 0.10 * step_gain);
    EXPECT_NEAR(vo2->model.time_index_s, time_index, 0.15 * time_index);
    EXPECT_GT(vo2->model.gain, 0.0) << "VO2 rises with the input code";
  }

  // The whole-session models: what physio fit gives on the session's grid CSV, with the
  // options recorded beside them, to 1e-9.
  ASSERT_EQ(sink.results.models.size(), 2u);
  ASSERT_FALSE(sink.results.grid_csv.empty());
  test::TempDir dir;
  const std::string csv = (dir.path() / "session.csv").string();
  std::ofstream(csv) << sink.results.grid_csv;
  for (const FinalModel& m : sink.results.models) {
    ASSERT_NE(m.model.status, identification::FitStatus::failed) << m.model.message;
    const std::string out = (dir.path() / (m.column + ".json")).string();
    const test::RunResult r =
        test::run({PHYSIO_BIN, "fit", "--csv", csv, "--input", "phase", "--output", m.column, "--kernel", "ss", "--order",
                   std::to_string(m.options.order), "--baseline-samples", std::to_string(m.options.baseline_samples),
                   "--json", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(out);
    const nlohmann::json fit = nlohmann::json::parse(in, nullptr, false);
    ASSERT_FALSE(fit.is_discarded());
    const auto close = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
    EXPECT_TRUE(close(fit["gain"].get<double>(), m.model.gain)) << m.column << ": " << fit["gain"] << " vs " << m.model.gain;
    EXPECT_TRUE(close(fit["time_index_s"].get<double>(), m.model.time_index_s)) << m.column;
    EXPECT_TRUE(close(fit["noise_variance"].get<double>(), m.model.noise_variance)) << m.column;
    const auto& g = fit["impulse_response"];
    ASSERT_EQ(g.size(), static_cast<std::size_t>(m.model.impulse_response.size()));
    for (std::size_t i = 0; i < g.size(); ++i)
      ASSERT_TRUE(close(g[i].get<double>(), m.model.impulse_response[static_cast<Eigen::Index>(i)])) << m.column << " g" << i;
  }
}

}  // namespace
}  // namespace physiod::daemon::session
