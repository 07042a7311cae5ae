// Live identification of a session (see live_identification.h).
#include "daemon/session/live_identification.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace physiod::daemon::session {
namespace {

constexpr const char* kColumns[2][2] = {{"vo2_ml_min", "vo2_ml_min_kg"}, {"vco2_ml_min", "vco2_ml_min_kg"}};

const std::optional<double>& value_of(const signal::BreathRecord& b, LiveOutput o) {
  return o == LiveOutput::vo2 ? b.vo2_ml_min : b.vco2_ml_min;
}

}  // namespace

bool BreathCleaning::outlier() const {
  const auto is = [](const std::optional<signal::BreathJudgement>& j) {
    return j && j->verdict == signal::BreathVerdict::outlier;
  };
  return is(vo2) || is(vco2);
}

LiveIdentificationCreated LiveIdentification::create(const LiveIdentificationOptions& o) {
  if (o.snapshot_period_samples < 1) return {std::nullopt, "snapshot_period_samples must be at least 1"};
  if (o.mass_kg && !(std::isfinite(*o.mass_kg) && *o.mass_kg > 0.0)) return {std::nullopt, "mass_kg must be positive"};
  std::vector<Channel> channels;
  for (LiveOutput out : {LiveOutput::vo2, LiveOutput::vco2}) {
    signal::OnlineBreathFilterCreated f = signal::OnlineBreathFilter::create(o.cleaning);
    if (!f.filter) return {std::nullopt, "breath cleaning: " + f.message};
    signal::StreamingResamplerCreated g = signal::StreamingResampler::create(o.grid);
    if (!g.resampler) return {std::nullopt, "1-s grid: " + g.message};
    identification::LiveFirCreated e = identification::LiveFir::create(o.fir);
    if (!e.estimator) return {std::nullopt, "live FIR: " + e.message};
    signal::PhaseHold input;
    // Rest's code from before the session's first grid point: the athlete starts at rest.
    input.change(-o.grid.period_s, 0.0);
    channels.push_back(Channel{out, kColumns[static_cast<int>(out)][o.mass_kg ? 1 : 0], std::move(*f.filter),
                               std::move(*g.resampler), std::move(input), std::move(*e.estimator)});
  }
  return {LiveIdentification(o, std::move(channels)), ""};
}

LiveIdentification::LiveIdentification(const LiveIdentificationOptions& options, std::vector<Channel> channels)
    : options_(options), channels_(std::move(channels)), last_change_t_s_(-options.grid.period_s) {}

void LiveIdentification::phase(double t_s, ExercisePhase p) {
  const int code = identification_input(p, input_code_);
  if (code == input_code_) return;
  input_code_ = code;
  // The change takes effect from t_s unless a grid point at or after it was already fed
  // (the grid runs a breath late, the detector up to two strides): then just after that
  // point, so that no model input already used is rewritten.
  double at = std::max(t_s, std::nextafter(last_change_t_s_, std::numeric_limits<double>::infinity()));
  for (const Channel& c : channels_)
    if (const std::optional<long> next = c.grid.next_index())
      at = std::max(at, std::nextafter(static_cast<double>(*next - 1) * options_.grid.period_s,
                                       std::numeric_limits<double>::infinity()));
  last_change_t_s_ = at;
  for (Channel& c : channels_) c.input.change(at, static_cast<double>(code));
}

BreathCleaning LiveIdentification::breath(double t_s, const signal::BreathRecord& b,
                                          std::vector<LiveSnapshot>& snapshots) {
  BreathCleaning r;
  r.vo2 = feed(channels_[0], t_s, value_of(b, LiveOutput::vo2), snapshots);
  r.vco2 = feed(channels_[1], t_s, value_of(b, LiveOutput::vco2), snapshots);
  return r;
}

std::optional<signal::BreathJudgement> LiveIdentification::feed(Channel& c, double t_s, std::optional<double> value,
                                                                std::vector<LiveSnapshot>& snapshots) {
  if (!value) return std::nullopt;
  signal::BreathJudgement j = c.filter.feed(t_s, *value);
  if (j.verdict != signal::BreathVerdict::accepted && j.verdict != signal::BreathVerdict::warming_up) return j;
  const signal::ResampleFeed points = c.grid.feed(t_s, *value);
  for (const signal::GridPoint& p : points.points) {
    c.fir.feed(c.input.at(p.t_s), p.value);
    if (c.fir.state() != identification::LiveState::tracking || p.index % options_.snapshot_period_samples != 0)
      continue;
    LiveSnapshot s;
    s.output = c.output;
    s.column = c.column;
    s.t_s = p.t_s;
    s.state = c.fir.state();
    s.counters = c.fir.counters();
    // Per kg by scaling the model of the absolute values (exact: scaled_output, fir.h).
    // Fed per kg, the live ML tuning lands elsewhere (a gain 42 % low on the virtual
    // athlete at 70 kg, tests/daemon/live_identification_test.cpp): it is not yet
    // invariant to the output's scale.
    s.model = c.fir.fir_model(true);
    if (options_.mass_kg) s.model = identification::scaled_output(std::move(s.model), 1.0 / *options_.mass_kg);
    s.software = options_.software;
    snapshots.push_back(std::move(s));
  }
  return j;
}

}  // namespace physiod::daemon::session
