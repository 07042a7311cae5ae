// The closed-loop simulated athlete of physiod --simulate (daemon/simulated_athlete.h):
//  - under the stairs protocol controller (model/protocol/controller.h, driven here directly
//    with the virtual athlete's HR and the athlete's phase, no daemon), over a 12-minute
//    session: the cues are given, each go cue followed within the controller's 20 s, at
//    least 2 periods complete, and HR stays mostly between 55 % and 85 % of HRmax;
//  - without cues, the old open-loop script (rest 2 min, up 3, down 2, rest 1);
//  - its ankle, stitched online stride by stride as the athlete obeys, read through the
//    ICM-20948 model and the real driver, gives the phase detector the athlete's phases.
// Seeds: the athlete's reaction delays 5 and its ankle 20240611 (the options' defaults),
// the virtual athlete's breaths 1; everything runs in simulated time (no clock).
#include "daemon/simulated_athlete.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "model/kinetics/virtual_athlete.h"
#include "model/phase/phase_detector.h"
#include "model/protocol/controller.h"
#include "tests/support/simulated_imu.h"

namespace physiod::daemon {
namespace {

namespace imu = drivers::imu;
constexpr double kStep_s = 0.1;           // the loop's step, as the virtual athlete's
constexpr double kTick_s = 1.0;           // the controller's clock tick
constexpr double kSession_s = 720.0;      // the protocol's 12 minutes
constexpr double kAgeYears = 30.0;
constexpr std::int64_t kMs = 1'000'000;

// The athlete physiod --simulate breathes (daemon.cpp: simulated_gas()).
kinetics::AthleteOptions breathing_athlete() {
  kinetics::AthleteOptions a;
  a.age_years = kAgeYears;
  a.vo2max_ml_kg_min = 38.0;
  a.hr_rest_bpm = 70.0;
  return a;
}

struct ClosedLoop {
  int go_cues = 0, followed = 0, not_followed = 0, periods = 0;
  double worst_latency_s = 0.0;
  double in_band_fraction = 0.0;  // of the time from the first climb to the end
  double hr_min_pct = 100.0, hr_max_pct = 0.0;
};

ClosedLoop run_protocol(SimulatedAthlete& athlete) {
  kinetics::VirtualAthlete body(breathing_athlete());
  protocol::ProtocolOptions po;
  po.age_years = kAgeYears;
  protocol::ProtocolControllerCreated created = protocol::ProtocolController::create(po);
  EXPECT_TRUE(created.controller.has_value()) << created.message;
  protocol::ProtocolController& controller = *created.controller;
  ClosedLoop out;
  auto handle = [&](const protocol::FeedResult& r) {
    for (const protocol::ProtocolEvent& e : r.events) {
      if (e.kind == protocol::EventKind::cue) {
        athlete.cue_at(e.cue, e.t_s);
        if (e.cue == protocol::Cue::go_up || e.cue == protocol::Cue::go_down) ++out.go_cues;
        std::printf("  %6.1f s cue %s at HR %.1f bpm\n", e.t_s, std::string(protocol::to_string(e.cue)).c_str(),
                    e.hr_bpm);
      }
      if (e.kind == protocol::EventKind::cue_followed) {
        ++out.followed;
        out.worst_latency_s = std::max(out.worst_latency_s, e.duration_s);
      }
      if (e.kind == protocol::EventKind::cue_not_followed) ++out.not_followed;
      if (e.kind == protocol::EventKind::period_completed) out.periods = e.periods;
    }
  };
  handle(controller.start(0.0));
  ExercisePhase shown = ExercisePhase::rest;
  int in_band = 0, counted = 0;
  bool climbed = false;
  for (long k = 1; k * kStep_s <= kSession_s + kTick_s; ++k) {
    const double t = static_cast<double>(k) * kStep_s;
    for (const signal::BreathRecord& b : body.advance_to(t, phase_of(athlete.activity_at(t))))
      handle(controller.feed(protocol::HrSample{b.t_s, *b.hr_bpm}));
    if (const ExercisePhase p = athlete.phase_at(t); p != shown) {
      shown = p;
      handle(controller.feed(protocol::PhaseChange{t, p}));
    }
    if (k % static_cast<long>(kTick_s / kStep_s) == 0) handle(controller.tick(t));
    climbed |= athlete.activity_at(t) == Activity::ascending;
    if (!climbed || t > kSession_s) continue;
    const double pct = 100.0 * body.hr_bpm() / controller.hr_max_bpm();
    out.hr_min_pct = std::min(out.hr_min_pct, pct);
    out.hr_max_pct = std::max(out.hr_max_pct, pct);
    ++counted;
    in_band += pct >= 55.0 && pct <= 85.0;
  }
  out.in_band_fraction = counted ? static_cast<double>(in_band) / counted : 0.0;
  return out;
}

TEST(SimulatedAthlete, ObeysTheProtocolOverATwelveMinuteSession) {
  SimulatedAthlete athlete;
  const ClosedLoop r = run_protocol(athlete);
  std::printf("[ measured ] 12-min protocol session, closed loop: %d go cues, %d followed (worst latency %.1f s), "
              "%d not followed, %d periods, HR %.1f-%.1f %% HRmax, %.1f %% of the time from the first climb "
              "within 55-85 %%\n",
              r.go_cues, r.followed, r.worst_latency_s, r.not_followed, r.periods, r.hr_min_pct, r.hr_max_pct,
              100.0 * r.in_band_fraction);
  EXPECT_GE(r.periods, 2);
  EXPECT_GE(r.go_cues, 4);
  EXPECT_EQ(r.not_followed, 0);
  EXPECT_GE(r.followed, r.go_cues - 1);  // the last may come too close to the end to be followed
  EXPECT_LE(r.worst_latency_s, 20.0);
  EXPECT_GE(r.in_band_fraction, 0.9);
  EXPECT_LT(r.hr_max_pct, 90.0);  // the safety stop never needed
}

TEST(SimulatedAthlete, ASlowAthleteIsCaughtNotFollowing) {
  // The measure above can fail: an athlete who takes longer than the controller's 20 s to
  // react is reported, and HR leaves the band.
  constexpr double kSlowReaction_s = 30.0;
  SimulatedAthleteOptions o;
  o.reaction_min_s = o.reaction_max_s = kSlowReaction_s;
  SimulatedAthlete athlete(o);
  const ClosedLoop r = run_protocol(athlete);
  EXPECT_GE(r.not_followed, 2);
  EXPECT_GT(r.worst_latency_s, 20.0);
  EXPECT_LT(r.in_band_fraction, 0.9);
}

TEST(SimulatedAthlete, WithoutCuesPlaysTheOpenLoopScript) {
  SimulatedAthlete athlete;
  // Second by second over two cycles, away from the switches (a stride or a landing late).
  const AthleteScript s;
  int agree = 0, total = 0;
  for (double t = 0.5; t < 2 * s.period_s; t += 1.0) {
    const double u = std::fmod(t, s.period_s);
    Activity expected = Activity::rest;
    if (u >= s.rest_s && u < s.rest_s + s.ascend_s) expected = Activity::ascending;
    if (u >= s.rest_s + s.ascend_s && u < s.rest_s + s.ascend_s + s.descend_s) expected = Activity::descending;
    ++total;
    agree += athlete.activity_at(t) == expected;
    EXPECT_FALSE(athlete.following_cues_at(t));
  }
  EXPECT_GE(agree, total - 2 * 3 * 4);  // 4 s at each of 3 switches a cycle
  EXPECT_EQ(athlete.activity_at(2 * s.period_s + 60.0), Activity::rest);
}

TEST(SimulatedAthlete, CuesTakeOverAndTheScriptComesBackAfterTheTimeout) {
  SimulatedAthleteOptions o;
  SimulatedAthlete athlete(o);
  EXPECT_EQ(athlete.activity_at(30.0), Activity::rest);
  athlete.cue_at(protocol::Cue::go_up, 30.0);  // the script would rest until 120 s
  EXPECT_EQ(athlete.activity_at(30.0 + o.reaction_max_s + 1.0), Activity::ascending);
  EXPECT_TRUE(athlete.following_cues_at(30.0 + o.reaction_max_s + 1.0));
  athlete.cue_at(protocol::Cue::stop, 60.0);
  EXPECT_EQ(athlete.activity_at(60.0 + o.reaction_max_s + 2.0), Activity::rest);
  // Still standing long after the script would have climbed (120 s), until the timeout.
  EXPECT_EQ(athlete.activity_at(200.0), Activity::rest);
  const double back_s = 60.0 + o.reaction_max_s + o.cue_timeout_s + 2.0;
  EXPECT_FALSE(athlete.following_cues_at(back_s));
  // The script again from its start: rest, then the climb rest_s later.
  EXPECT_EQ(athlete.activity_at(back_s + o.script.rest_s - 10.0), Activity::rest);
  EXPECT_EQ(athlete.activity_at(back_s + o.script.rest_s + 10.0), Activity::ascending);
}

TEST(SimulatedAthlete, HeartRateCrossesTheProtocolThresholds) {
  // Climbing long enough brings HR above 85 % of the protocol's HRmax (and under its 90 %
  // stop); descending or resting brings it under 60 %.
  const double hr_max = protocol::hr_max_bpm_for_age(kAgeYears);
  for (const auto& [phase, lo, hi] : {std::tuple{ExercisePhase::ascending, 0.85, 0.90},
                                      std::tuple{ExercisePhase::descending, 0.0, 0.60},
                                      std::tuple{ExercisePhase::rest, 0.0, 0.60}}) {
    kinetics::AthleteOptions a = breathing_athlete();
    a.artefacts = false;
    kinetics::VirtualAthlete body(a);
    body.advance_to(300.0, phase);
    EXPECT_GE(body.hr_bpm() / hr_max, lo) << to_string(phase);
    EXPECT_LT(body.hr_bpm() / hr_max, hi) << to_string(phase);
  }
}

ExercisePhase detected_at(const std::vector<phase::PhaseSegment>& track, double t_s) {
  for (const phase::PhaseSegment& p : track)
    if (t_s >= p.t_start_s && t_s < p.t_end_s) return p.phase;
  return track.back().phase;
}

TEST(SimulatedAthlete, StitchedAnkleGivesThePhaseDetectorTheAthletesPhases) {
  auto athlete = std::make_shared<SimulatedAthlete>();
  // Cues as a coach would give them, mid-flight and at landings: climb at 60 s (before the
  // script would), down mid-flight, up again, stand on the stairs, up, down.
  const std::vector<std::pair<double, protocol::Cue>> cues{
      {60.0, protocol::Cue::go_up},   {125.0, protocol::Cue::go_down}, {170.0, protocol::Cue::go_up},
      {215.0, protocol::Cue::stop},   {245.0, protocol::Cue::go_up},   {290.0, protocol::Cue::go_down}};
  constexpr double kRun_s = 340.0;
  test::SimulatedImu chip([athlete](double t_s) { return athlete->motion_at(t_s); });
  // The athlete's phase on a 0.1 s grid, kept as it goes (the athlete keeps 30 s of it).
  constexpr std::int64_t kGridMs = 100;
  std::vector<ExercisePhase> truth;
  std::size_t next_cue = 0;
  for (std::int64_t now = 0; now < static_cast<std::int64_t>(kRun_s * 1000) * kMs; now += kMs) {
    const double t_s = static_cast<double>(now) / 1e9;
    if (next_cue < cues.size() && t_s >= cues[next_cue].first) athlete->cue_at(cues[next_cue++].second, t_s);
    if (now % (kGridMs * kMs) == 0) truth.push_back(athlete->phase_at(t_s));
    chip.step(now);
  }
  ASSERT_EQ(chip.driver->state(), imu::Icm20948::State::streaming) << chip.driver->status_message();
  const phase::PhaseTrack track = chip.detect();
  ASSERT_TRUE(track.ok) << track.message;
  ASSERT_FALSE(track.segments.empty());

  // Agreement with the athlete's phase (landings and turns are level), leaving out 4 s
  // after each change (the detector confirms a change in two strides).
  constexpr double kSettle_s = 4.0;
  int agree = 0, total = 0;
  bool seen[4] = {false, false, false, false};
  double changed_s = -kSettle_s;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double t = static_cast<double>(i) * static_cast<double>(kGridMs) / 1000.0;
    if (i > 0 && truth[i] != truth[i - 1]) changed_s = t;
    const ExercisePhase detected = detected_at(track.segments, t);
    seen[static_cast<int>(detected)] = true;
    if (t < changed_s + kSettle_s) continue;
    ++total;
    agree += detected == truth[i];
  }
  const double agreement = static_cast<double>(agree) / total;
  std::printf("[ measured ] closed-loop ankle -> ICM-20948 model -> driver -> phase detector over %.0f s with %zu "
              "cues: %ld strides, %zu phase changes, time agreement %.1f %% (%d of %d points)\n",
              kRun_s, cues.size(), track.counters.strides, track.changes.size(), 100.0 * agreement, agree, total);
  EXPECT_GE(agreement, 0.90);
  EXPECT_TRUE(seen[static_cast<int>(ExercisePhase::rest)]);
  EXPECT_TRUE(seen[static_cast<int>(ExercisePhase::ascending)]);
  EXPECT_TRUE(seen[static_cast<int>(ExercisePhase::descending)]);
}

}  // namespace
}  // namespace physiod::daemon
