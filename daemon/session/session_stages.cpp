// The session's stages (see session_stages.h).
#include "daemon/session/session_stages.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <utility>

#include "model/text/number_format.h"
#include "model/text/utc_time.h"

namespace physiod::daemon::session {
namespace {

// The detector for an IMU rate, or none with the reason: it refuses rates below 40 Hz
// (model/phase/phase_detector.h), which the chip can be configured to (down to 4.4 Hz).
std::optional<phase::PhaseDetector> make_detector(double rate_hz, Logger& log) {
  phase::PhaseDetectorOptions o;
  o.rate_hz = rate_hz;
  phase::PhaseDetectorCreated c = phase::PhaseDetector::create(o);
  if (!c.detector) log.warning("physiod: no phase detection at the IMU's " + text::shortest(rate_hz) + " Hz: " + c.message);
  return std::move(c.detector);
}

// Where a resume's rebuild publishes: nowhere, since the store and the watch had it all
// before the stop.
class MutedSink final : public PipelineSink {
 public:
  void imu_sample(double, const drivers::imu::ImuSample&, const drivers::imu::ImuSample&) override {}
  void stride(const phase::StrideEvent&) override {}
  void phase_change(const phase::PhaseChange&) override {}
  void breath(double, const signal::BreathRecord&, const BreathCleaning&) override {}
  void device_status(double, const DeviceStatusInput&) override {}
  void protocol_event(const protocol::ProtocolEvent&) override {}
  void zone(const ZoneReport&) override {}
  void model_snapshot(const LiveSnapshot&) override {}
  void session_started(std::int64_t, std::int64_t, double) override {}
  void session_stopped(std::int64_t, double, const std::string&, const SessionResults&) override {}
  void session_resumed(const ResumedSession&) override {}
  void marker(double, const std::string&) override {}
};

}  // namespace

SessionStages::SessionStages(double imu_rate_hz, std::int64_t t0_ns, PipelineSink& sink, Logger& log,
                             LiveIdentificationOptions live)
    : sink_(sink),
      out_(&sink_),
      live_log_(log),
      log_(&log),
      live_options_(std::move(live)),
      t0_ns_(t0_ns),
      rate_hz_(imu_rate_hz),
      detector_(make_detector(rate_hz_, *log_)) {}

void SessionStages::set_imu_rate(double rate_hz) {
  if (rate_hz <= 0.0 || rate_hz == rate_hz_) return;
  rate_hz_ = rate_hz;
  log_->info("physiod: phase detector at the IMU's " + text::shortest(rate_hz_) + " Hz");
  detector_ = make_detector(rate_hz_, *log_);
}

StagesStatus SessionStages::status() const {
  StagesStatus s;
  s.imu_samples = imu_samples_;
  s.breaths = breaths_;
  s.session_id = session_id_;
  if (imu_samples_ > 0 && detector_) {
    s.phase = detector_->phase();
    s.phase_confidence = detector_->phase_confidence();
  }
  return s;
}

void SessionStages::process(const MergedInput& m) {
  const double t_s = session_time_s(m.t_ns);
  if (const auto* c = std::get_if<SessionControl>(&m.item)) {
    control(*c, m.t_ns);
    return;
  }
  tick(t_s);
  if (const auto* s = std::get_if<drivers::imu::ImuSample>(&m.item)) {
    feed_imu(t_s, *s);
  } else if (const auto* b = std::get_if<signal::BreathRecord>(&m.item)) {
    feed_breath(t_s, *b);
  } else {
    out_->device_status(t_s, std::get<DeviceStatusInput>(m.item));
  }
}

void SessionStages::control(const SessionControl& c, std::int64_t t_ns) {
  if (c.kind == SessionControl::Kind::marker) {
    // A marker that comes after its session stopped is not this session's (the manager
    // stores it with the finished session instead, or refuses it while the stop is stored).
    if (session_id_ == c.session_id) out_->marker(c.marker_t_s, c.marker_text);
    return;
  }
  if (c.kind == SessionControl::Kind::calibration) {
    between_sessions_ = c.calibration;
    if (!session_id_) calibration_ = between_sessions_;  // a session keeps its own to its end
  } else if (c.kind == SessionControl::Kind::resume) {
    resume(c, t_ns);
  } else if (c.kind == SessionControl::Kind::start) {
    // The session clock restarts at the start, and the athlete starts at rest: a new
    // detector, so nothing of the time before (a warm-up walk) carries into the session.
    t0_ns_ = t_ns;
    detector_ = make_detector(rate_hz_, *log_);
    session_id_ = c.session_id;
    started_utc_ = c.started_utc;
    log_->info("physiod: session " + std::to_string(c.session_id) + " started");
    out_->session_started(c.session_id, t0_ns_, rate_hz_);
    // The request's athlete was checked against the controller's own ranges
    // (api/session_json.cpp); a refusal here is a bug, and the session runs without cues.
    protocol::ProtocolControllerCreated p = protocol::ProtocolController::create(c.protocol);
    protocol_ = std::move(p.controller);
    if (!protocol_) log_->error("physiod: session " + std::to_string(c.session_id) + " runs without cues: " + p.message);
    next_tick_s_ = kTickPeriod_s;
    last_cue_ = protocol::Cue::stop;
    protocol_ended_ = false;
    stop_due_s_.reset();
    calibration_ = c.calibration;
    for (const std::string& w : c.calibration_warnings)
      log_->warning("physiod: session " + std::to_string(c.session_id) + ": " + w);
    if (protocol_) publish(protocol_->start(0.0));
    LiveIdentificationOptions live = live_options_;
    live.mass_kg = c.mass_kg;
    live.software = c.software;
    LiveIdentificationCreated l = LiveIdentification::create(live);
    live_ = std::move(l.identification);
    if (!live_) log_->error("physiod: session " + std::to_string(c.session_id) + " runs without live models: " + l.message);
  } else if (session_id_ == c.session_id) {
    const double t_s = session_time_s(t_ns);
    tick(t_s);
    if (session_id_ == c.session_id) finish(t_s, c.ended_utc);  // unless the recovery's end came first
  }
}

void SessionStages::finish(double t_s, const std::string& asked_ended_utc) {
  const std::int64_t id = *session_id_;
  const SessionResults results = live_ ? live_->finish() : SessionResults{};
  // The recovery's end has no request: the session's UTC start plus its duration.
  const std::string ended_utc =
      !asked_ended_utc.empty()
          ? asked_ended_utc
          : text::utc_text(started_utc_ + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                                              std::chrono::duration<double>(t_s)));
  out_->session_stopped(id, t_s, ended_utc, results);
  log_->info("physiod: session " + std::to_string(id) + " stopped" + (asked_ended_utc.empty() ? " (its recovery ended)" : ""));
  session_id_.reset();
  protocol_.reset();
  live_.reset();
  stop_due_s_.reset();
  calibration_ = between_sessions_;
}

void SessionStages::resume(const SessionControl& c, std::int64_t t_ns) {
  if (!c.resume || !c.resume->rebuild) return;
  const SessionResume& r = *c.resume;
  // The committed inputs through these very stages, on the stored session clock (its
  // start at 0) and muted: afterwards the detector, the controller and the live models
  // hold what they held when the last committed input went through them live. The
  // detector then sees the time without a daemon as a gap in the IMU samples (an event),
  // and the controller's timers fire through it (hr_lost, a cue not followed).
  const double live_rate_hz = rate_hz_;
  MutedSink muted;
  out_ = &muted;
  // The rebuild's log is its errors alone (its cues and phases were logged live).
  std::ostringstream held;
  Logger quiet(held, LogLevel::error);
  log_ = &quiet;
  rebuilding_ = true;
  t0_ns_ = 0;
  session_id_.reset();
  std::string error;
  try {
    error = r.rebuild(*this);
  } catch (const std::exception& e) {
    error = e.what();
  }
  log_ = &live_log_;
  rebuilding_ = false;
  if (!held.str().empty()) log_->error("physiod: rebuilding session " + std::to_string(c.session_id) + ": " + held.str());
  if (!error.empty() || session_id_ != c.session_id) {
    log_->error("physiod: session " + std::to_string(c.session_id) + " resumes without its stages' state: " +
               (error.empty() ? "its stored inputs do not start it" : error));
    if (session_id_ != c.session_id) {  // fresh stages under the same id, rather than none
      SessionControl start = c;
      start.kind = SessionControl::Kind::start;
      control(start, 0);
    }
  }
  out_ = &sink_;
  set_imu_rate(live_rate_hz);  // the chip's rate now (a new detector only if it changed)
  t0_ns_ = t_ns - static_cast<std::int64_t>(std::llround(r.t_s * 1e9));
  started_utc_ = c.started_utc;
  log_->info("physiod: session " + std::to_string(c.session_id) + " resumed at " + text::fixed(r.t_s, 1) + " s, " +
            text::fixed(r.gap_s, 1) + " s after its last commit");
  out_->session_resumed(ResumedSession{c.session_id, t0_ns_, r.t_s, r.gap_s, r.last_seq, protocol_ended_, last_cue_});
}

void SessionStages::tick(double t_s) {
  if (!protocol_) return;
  // One tick per whole second passed, each at its own time, so that a timer fires at the
  // second it is due even after a gap in the inputs.
  while (next_tick_s_ <= t_s) {
    publish(protocol_->tick(next_tick_s_));
    next_tick_s_ += kTickPeriod_s;
  }
  // The recovery's end stops the session, at its own time. Not while a resume rebuilds:
  // the stop would be muted and lost; the first live input stops it instead.
  if (stop_due_s_ && t_s >= *stop_due_s_ && !rebuilding_) finish(*stop_due_s_, "");
}

void SessionStages::publish(const protocol::FeedResult& r) {
  for (const protocol::ProtocolEvent& e : r.events) {
    if (e.kind == protocol::EventKind::cue) last_cue_ = e.cue;
    if (e.kind == protocol::EventKind::session_ended) {
      protocol_ended_ = true;
      stop_due_s_ = e.t_s + protocol_->options().recovery_s;
    }
    if (e.kind == protocol::EventKind::cue)
      log_->info("physiod: cue " + std::string(protocol::to_string(e.cue)) + " at " + text::fixed(e.t_s, 1) + " s: " +
                e.reason);
    out_->protocol_event(e);
  }
}

void SessionStages::feed_breath(double t_s, const signal::BreathRecord& b) {
  ++breaths_;
  snapshots_.clear();
  // A breath the driver flagged (a value outside its plausible range) is not modelled.
  const BreathCleaning cleaning = live_ && b.flags.empty() ? live_->breath(t_s, b, snapshots_) : BreathCleaning{};
  out_->breath(t_s, b, cleaning);
  for (const LiveSnapshot& s : snapshots_) out_->model_snapshot(s);
  if (!protocol_) return;
  // A missing HR is the controller's "missing breath" (NaN), so that HR lost is timed
  // from the last valid one; a value the driver flagged implausible is NaN too.
  const bool hr_flagged =
      std::any_of(b.flags.begin(), b.flags.end(), [](const std::string& f) { return f.starts_with("hr_bpm "); });
  const double hr = b.hr_bpm && !hr_flagged ? *b.hr_bpm : protocol::kNoValue;
  publish(protocol_->feed(protocol::HrSample{t_s, hr}));
  ZoneReport z;
  z.t_s = t_s;
  z.hr_bpm = protocol_->smoothed_hr_bpm();
  z.hr_max_bpm = protocol_->hr_max_bpm();
  z.lower_bpm = protocol_->lower_bpm();
  z.upper_bpm = protocol_->upper_bpm();
  z.stop_bpm = protocol_->stop_bpm();
  z.hr_status = protocol_->hr_status();
  z.phase = protocol_->phase();
  z.outstanding = protocol_->outstanding_cue();
  z.stop_standing = protocol_->stop_standing();
  z.periods = protocol_->periods();
  out_->zone(z);
}

void SessionStages::feed_imu(double t_s, const drivers::imu::ImuSample& s) {
  const drivers::imu::ImuSample cal = calibration_.apply(s);
  out_->imu_sample(t_s, s, cal);
  ++imu_samples_;
  if (!detector_) return;
  const long gaps_before = detector_->counters().gaps;
  const phase::FeedResult r = detector_->feed({t_s, cal.accel_mps2, cal.gyro_rps, cal.mag_uT});
  if (detector_->counters().gaps > gaps_before) {
    // A gap the detector restarted its stance search at (more than its max_gap_s between
    // two samples: a bus drop, a reopened stream) is an event of the IMU, stored and shown.
    const double gap_s = previous_imu_s_ ? t_s - *previous_imu_s_ : 0.0;
    const std::uint64_t lost = s.sequence > previous_sequence_ + 1 ? s.sequence - previous_sequence_ - 1 : 0;
    const std::string detail = "gap of " + text::fixed(gap_s, 3) + " s in the IMU samples (" + std::to_string(lost) +
                               " lost by the driver's count): the phase detector restarts its stance search";
    log_->warning("physiod: " + detail);
    out_->device_status(t_s, DeviceStatusInput{"imu", drivers::DeviceState::streaming, detail, s.t_ns});
  }
  previous_imu_s_ = t_s;
  previous_sequence_ = s.sequence;
  if (r.stride) out_->stride(*r.stride);
  if (r.change) {
    const phase::PhaseChange& c = *r.change;
    log_->info("physiod: phase " + std::string(to_string(c.to)) + " (was " + std::string(to_string(c.from)) + ")");
    out_->phase_change(c);
    if (protocol_) publish(protocol_->feed(protocol::PhaseChange{c.t_s, c.to}));
    // The models' input changes when the new phase began, as near as the grid allows.
    if (live_) live_->phase(c.t_start_s, c.to);
  }
}

}  // namespace physiod::daemon::session
