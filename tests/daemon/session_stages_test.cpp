// The session's stages without a thread (daemon/session/session_stages.h): the protocol
// controller runs per session on the breaths' heart rate, its timers fire on the
// session-second ticks between breaths, every event reaches the sink with its zone, and
// nothing of the protocol runs outside a session.
#include "daemon/session/session_stages.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/session/protocol_json.h"
#include "model/common/units.h"

namespace physiod::daemon::session {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

class Recorder final : public PipelineSink {
 public:
  void imu_sample(double, const drivers::imu::ImuSample&, const drivers::imu::ImuSample&) override {}
  void stride(const phase::StrideEvent&) override {}
  void phase_change(const phase::PhaseChange&) override {}
  void breath(double t_s, const signal::BreathRecord&, const BreathCleaning& c) override {
    breath_t_s.push_back(t_s);
    cleaning.push_back(c);
  }
  void device_status(double t_s, const DeviceStatusInput& d) override { statuses.emplace_back(t_s, d); }
  void protocol_event(const protocol::ProtocolEvent& e) override { events.push_back(e); }
  void zone(const ZoneReport& z) override { zones.push_back(z); }
  void model_snapshot(const LiveSnapshot& s) override { snapshots.push_back(s); }
  void session_started(std::int64_t id, std::int64_t, double) override { sessions.push_back("start " + std::to_string(id)); }
  void session_stopped(std::int64_t id, double t_s, const std::string&, const SessionResults& r) override {
    results = r;
    stop_t_s = t_s;
    sessions.push_back("stop " + std::to_string(id));
  }
  void session_resumed(const ResumedSession& r) override {
    resumed.push_back(r);
    sessions.push_back("resume " + std::to_string(r.session_id));
  }
  void marker(double t_s, const std::string& text) override { markers.emplace_back(t_s, text); }

  std::vector<protocol::ProtocolEvent> of(protocol::EventKind k) const {
    std::vector<protocol::ProtocolEvent> out;
    for (const auto& e : events)
      if (e.kind == k) out.push_back(e);
    return out;
  }

  std::vector<double> breath_t_s;
  std::vector<protocol::ProtocolEvent> events;
  std::vector<ZoneReport> zones;
  std::vector<BreathCleaning> cleaning;
  std::vector<LiveSnapshot> snapshots;
  SessionResults results;
  std::vector<std::string> sessions;
  std::vector<ResumedSession> resumed;
  std::vector<std::pair<double, std::string>> markers;
  double stop_t_s = -1.0;
  std::vector<std::pair<double, DeviceStatusInput>> statuses;
};

MergedInput at(double t_s, MergedInput::Item item) {
  return {static_cast<std::int64_t>(std::llround(t_s * kNsPerS)), std::move(item)};
}

MergedInput breath(double t_s, std::optional<double> hr_bpm) {
  signal::BreathRecord b;
  b.vo2_ml_min = 1500.0;
  b.hr_bpm = hr_bpm;
  return at(t_s, b);
}

MergedInput status(double t_s) { return at(t_s, DeviceStatusInput{"gas", drivers::DeviceState::streaming, "", 0}); }

MergedInput start(double t_s, std::int64_t id, double hr_max_bpm) {
  SessionControl c{SessionControl::Kind::start, id, 0, "", {}};
  c.protocol.hr_max_bpm = hr_max_bpm;
  return at(t_s, c);
}

MergedInput stop(double t_s, std::int64_t id) { return at(t_s, SessionControl{SessionControl::Kind::stop, id, 0, "x", {}}); }

struct SessionStagesTest : ::testing::Test {
  std::ostringstream log_text;
  Logger log{log_text, LogLevel::debug};
  Recorder sink;
  SessionStages stages{100.0, 0, sink, log};
};

// A still IMU at 100 Hz with a 0.5-s hole (samples 201 to 250 lost): one IMU event at
// the first sample after it (2.51 s), naming the gap (0.51 s) and the count; none for the
// regular samples.
TEST_F(SessionStagesTest, AnImuGapIsAnEvent) {
  for (std::uint64_t k = 1; k < 400; ++k) {
    if (k >= 201 && k <= 250) continue;
    drivers::imu::ImuSample s;
    s.accel_mps2 = {0.0, 0.0, kStandardGravity_mps2};
    s.sequence = k;
    s.t_ns = static_cast<std::int64_t>(k) * kNsPerS / 100;
    stages.process(MergedInput{s.t_ns, s});
  }
  ASSERT_EQ(sink.statuses.size(), 1u);
  EXPECT_EQ(sink.statuses[0].second.device, "imu");
  EXPECT_DOUBLE_EQ(sink.statuses[0].first, 2.51);
  EXPECT_NE(sink.statuses[0].second.detail.find("gap of 0.510 s"), std::string::npos) << sink.statuses[0].second.detail;
  EXPECT_NE(sink.statuses[0].second.detail.find("(50 lost"), std::string::npos) << sink.statuses[0].second.detail;
}

TEST_F(SessionStagesTest, NoProtocolOutsideASession) {
  for (double t = 1; t <= 30; t += 3) stages.process(breath(t, 185.0));
  EXPECT_TRUE(sink.events.empty());
  EXPECT_TRUE(sink.zones.empty());
  EXPECT_EQ(sink.breath_t_s.size(), 10u);
}

// HRmax 190: the safety ceiling is 171 bpm (90 %). Breaths at 180 bpm from the session
// start: the ceiling holds from the first breath, so the stop comes at the first breath
// at least debounce_s (5 s) later, in any phase (here rest, no IMU).
TEST_F(SessionStagesTest, ACeilingGivesOneStopAndTheZoneSaysStop) {
  stages.process(start(100.0, 7, 190.0));
  for (double t = 3; t <= 30; t += 3) stages.process(breath(100.0 + t, 180.0));
  const auto cues = sink.of(protocol::EventKind::cue);
  ASSERT_EQ(cues.size(), 1u) << log_text.str();
  EXPECT_EQ(cues[0].cue, protocol::Cue::stop);
  EXPECT_DOUBLE_EQ(cues[0].t_s, 9.0);  // the session clock restarted at the start (t = 100 s)
  EXPECT_DOUBLE_EQ(cues[0].threshold_bpm, 171.0);
  ASSERT_EQ(sink.zones.size(), 10u);
  EXPECT_EQ(zone_name(sink.zones.back()), "stop");
  EXPECT_DOUBLE_EQ(sink.zones.back().hr_max_bpm, 190.0);
  EXPECT_TRUE(sink.zones.back().stop_standing);
  EXPECT_EQ(protocol_event_json(cues[0])["cue"], "stop");
  EXPECT_EQ(sink.of(protocol::EventKind::session_started).size(), 1u);
}

// No valid HR for more than hr_lost_s (10 s) after the last valid breath at 30 s: the
// tick of session second 41 says so, though no breath came (only device statuses).
TEST_F(SessionStagesTest, TicksFireTheTimersBetweenBreaths) {
  stages.process(start(0.0, 1, 190.0));
  for (double t = 3; t <= 30; t += 3) stages.process(breath(t, 130.0));
  for (double t = 31.5; t <= 45; t += 1.0) stages.process(status(t));
  const auto lost = sink.of(protocol::EventKind::hr_lost);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_DOUBLE_EQ(lost[0].t_s, 41.0);
  EXPECT_DOUBLE_EQ(lost[0].ref_t_s, 30.0);
  EXPECT_EQ(zone_name(sink.zones.back()), "in");  // 130 bpm: 68 % of 190
  // One input after a long gap fires every second's timers up to it: the session's end
  // at 720 s (12 min), and nothing after it.
  stages.process(status(725.0));
  const auto ended = sink.of(protocol::EventKind::session_ended);
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_DOUBLE_EQ(ended[0].t_s, 720.0);
}

TEST_F(SessionStagesTest, AStopEndsTheProtocolAndANewSessionStartsAfresh) {
  stages.process(start(0.0, 1, 190.0));
  for (double t = 3; t <= 30; t += 3) stages.process(breath(t, 180.0));
  stages.process(stop(31.0, 1));
  const std::size_t after_stop = sink.events.size();
  for (double t = 33; t <= 60; t += 3) stages.process(breath(t, 180.0));
  EXPECT_EQ(sink.events.size(), after_stop);
  stages.process(start(61.0, 2, 200.0));
  stages.process(breath(64.0, 120.0));
  EXPECT_EQ(sink.sessions, (std::vector<std::string>{"start 1", "stop 1", "start 2"}));
  EXPECT_DOUBLE_EQ(sink.zones.back().hr_max_bpm, 200.0);
  EXPECT_DOUBLE_EQ(sink.zones.back().t_s, 3.0);
  EXPECT_EQ(zone_name(sink.zones.back()), "in");  // 120 bpm: exactly 60 % of 200
  EXPECT_EQ(sink.of(protocol::EventKind::cue).size(), 1u);  // session 2 has none yet
}

MergedInput marker(double t_s, std::int64_t id, double marks_t_s, std::string text) {
  SessionControl c{SessionControl::Kind::marker, id, 0, "", {}};
  c.marker_t_s = marks_t_s;
  c.marker_text = std::move(text);
  return at(t_s, c);
}

// A coach's marker reaches the sinks at the time it marks, in the stream's order, for the
// running session only: one that comes after its session's stop (or for another) is not
// that session's.
TEST_F(SessionStagesTest, AMarkerReachesTheSinksForTheRunningSessionOnly) {
  stages.process(marker(1.0, 1, 1.0, "before"));
  stages.process(start(2.0, 1, 190.0));
  stages.process(breath(5.0, 120.0));
  stages.process(marker(6.0, 1, 4.5, "felt dizzy"));
  stages.process(marker(6.5, 2, 6.5, "another session's"));
  stages.process(stop(8.0, 1));
  stages.process(marker(8.5, 1, 8.2, "too late"));
  EXPECT_EQ(sink.markers, (std::vector<std::pair<double, std::string>>{{4.5, "felt dizzy"}}));
}

TEST_F(SessionStagesTest, AMissingOrFlaggedHeartRateIsAMissingBreath) {
  stages.process(start(0.0, 1, 190.0));
  stages.process(breath(3.0, std::nullopt));
  signal::BreathRecord flagged;
  flagged.hr_bpm = 180.0;
  flagged.flags.push_back("hr_bpm 180 outside 25..170");
  stages.process(at(6.0, flagged));
  ASSERT_EQ(sink.zones.size(), 2u);
  EXPECT_TRUE(std::isnan(sink.zones.back().hr_bpm));
  EXPECT_EQ(zone_name(sink.zones.back()), "");
  EXPECT_TRUE(zone_json(sink.zones.back())["zone"].is_null());
}

// A resume after an unclean stop: the stages of a second "process" are rebuilt from the
// first 121.5 s of a session's inputs (its committed ones) and go on with the rest, on a
// clock whose 0 is 1000 s later (a new process's). With no time lost between (gap 0), the
// rows after the resume equal those of the session run without a stop, number for
// number: the controller, its timers and the live models stood where they were. Nothing
// of the rebuild is published, and the resume tells the last cue given.
TEST_F(SessionStagesTest, AResumeGoesOnAsIfNothingHadStopped) {
  // HR 190 max: 130 bpm (in the zone), then 175 (over the ceiling of 171: a stop), then 120.
  std::vector<MergedInput> inputs{start(0.0, 3, 190.0)};
  for (double t = 3; t <= 240; t += 3) inputs.push_back(breath(t, t < 90 ? 130.0 : t < 150 ? 175.0 : 120.0));
  const double resume_s = 121.5;  // between two breaths
  for (const MergedInput& m : inputs) stages.process(m);
  const std::vector<protocol::ProtocolEvent> all_events = sink.events;
  const std::vector<ZoneReport> all_zones = sink.zones;

  Recorder resumed_sink;
  SessionStages resumed{100.0, 0, resumed_sink, log};
  SessionControl c{SessionControl::Kind::resume, 3, 0, "", {}};
  SessionResume r;
  r.t_s = resume_s;
  r.last_seq = 77;
  r.rebuild = [&inputs, resume_s](SessionStages& s) {
    for (const MergedInput& m : inputs)
      if (m.t_ns <= static_cast<std::int64_t>(resume_s * kNsPerS)) s.process(m);
    return std::string();
  };
  c.resume = r;
  const std::int64_t later_ns = 1000 * kNsPerS;  // the new process's clock at the resume
  resumed.process(MergedInput{later_ns + static_cast<std::int64_t>(resume_s * kNsPerS), c});
  EXPECT_EQ(resumed_sink.sessions, (std::vector<std::string>{"resume 3"}));
  EXPECT_TRUE(resumed_sink.events.empty());  // the rebuild is muted
  EXPECT_TRUE(resumed_sink.zones.empty());
  ASSERT_EQ(resumed_sink.resumed.size(), 1u);
  EXPECT_EQ(resumed_sink.resumed[0].last_seq, 77);
  EXPECT_DOUBLE_EQ(resumed_sink.resumed[0].t_s, resume_s);
  EXPECT_EQ(resumed_sink.resumed[0].t0_ns, later_ns);
  EXPECT_EQ(resumed_sink.resumed[0].standing_cue, protocol::Cue::stop);  // the ceiling's, at 96 s
  for (MergedInput m : inputs)
    if (m.t_ns > static_cast<std::int64_t>(resume_s * kNsPerS)) {
      m.t_ns += later_ns;
      resumed.process(m);
    }

  std::vector<std::string> expected, got;
  for (const auto& e : all_events)
    if (e.t_s > resume_s) expected.push_back(protocol_event_json(e).dump());
  for (const auto& e : resumed_sink.events) got.push_back(protocol_event_json(e).dump());
  EXPECT_FALSE(expected.empty());
  EXPECT_EQ(got, expected);
  std::vector<std::string> expected_zones, got_zones;
  for (const ZoneReport& z : all_zones)
    if (z.t_s > resume_s) expected_zones.push_back(zone_json(z).dump());
  for (const ZoneReport& z : resumed_sink.zones) got_zones.push_back(zone_json(z).dump());
  EXPECT_EQ(got_zones.size(), 40u);
  EXPECT_EQ(got_zones, expected_zones);
}

// A rebuild that fails (the file unreadable): the session goes on under its id with fresh
// stages, and says so in the log.
TEST_F(SessionStagesTest, AResumeWhoseRebuildFailsGoesOnAfresh) {
  SessionControl c{SessionControl::Kind::resume, 4, 0, "", {}};
  c.protocol.hr_max_bpm = 190.0;
  SessionResume r;
  r.t_s = 50.0;
  r.rebuild = [](SessionStages&) { return std::string("disk I/O error"); };
  c.resume = r;
  stages.process(MergedInput{0, c});
  stages.process(breath(3.0, 130.0));
  EXPECT_EQ(sink.sessions, (std::vector<std::string>{"resume 4"}));
  EXPECT_NE(log_text.str().find("resumes without its stages' state: disk I/O error"), std::string::npos) << log_text.str();
  ASSERT_EQ(sink.zones.size(), 1u);
  EXPECT_DOUBLE_EQ(sink.zones[0].t_s, 53.0);
}

// The protocol's 720 s, then its 120 s of recovery: the session stops by itself at 840 s
// (no stop asked), its results out; breaths after it are outside any session.
TEST_F(SessionStagesTest, TheSessionStopsItselfWhenItsRecoveryEnds) {
  stages.process(start(0.0, 5, 190.0));
  for (double t = 3; t <= 900; t += 3) stages.process(breath(t, 130.0));
  EXPECT_EQ(sink.sessions, (std::vector<std::string>{"start 5", "stop 5"}));
  const auto ended = sink.of(protocol::EventKind::session_ended);
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_DOUBLE_EQ(ended[0].t_s, 720.0);
  EXPECT_DOUBLE_EQ(sink.stop_t_s, 840.0);
  ASSERT_FALSE(sink.zones.empty());
  EXPECT_LE(sink.zones.back().t_s, 840.0);
  EXPECT_NE(log_text.str().find("session 5 stopped (its recovery ended)"), std::string::npos) << log_text.str();
  stages.process(stop(901.0, 5));  // a stop asked later changes nothing
  EXPECT_EQ(sink.sessions.size(), 2u);
}

}  // namespace
}  // namespace physiod::daemon::session
