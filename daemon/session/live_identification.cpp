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
    const double u = c.input.at(p.t_s);
    c.fir.feed(u, p.value);
    c.grid_u.t_s.push_back(p.t_s);
    c.grid_u.value.push_back(u);
    if (std::isfinite(p.value)) {
      c.grid_y.t_s.push_back(p.t_s);
      c.grid_y.value.push_back(options_.mass_kg ? p.value / *options_.mass_kg : p.value);
    }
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

identification::FirOptions LiveIdentification::final_options() const {
  identification::FirOptions o;
  o.kernel = options_.fir.kernel;
  o.order = options_.fir.order;
  o.baseline_samples = options_.fir.baseline_samples;
  o.prewindow = options_.fir.prewindow;
  o.tune = options_.fir.tune;
  o.sample_time_s = options_.grid.period_s;
  return o;
}

SessionResults LiveIdentification::finish() const {
  SessionResults r;
  // The grid's input is the same for both outputs where both have points; the CSV's phase
  // is the VO2 channel's (an output's gaps leave its cells empty, never its input's).
  std::vector<signal::Channel> csv{{"phase", channels_[0].grid_u}};
  for (const Channel& c : channels_) csv.push_back({c.column, c.grid_y});
  const signal::CsvText text = signal::format_session_csv(csv);
  if (text.status == signal::CsvStatus::ok && !channels_[0].grid_u.t_s.empty()) r.grid_csv = text.text;
  // Each model from the CSV's own channels, as physio fit reads them back (the CSV's
  // numbers are the shortest forms that read back to the same doubles).
  for (const Channel& c : channels_) {
    const signal::GriddedPair g = signal::grid_input_output(csv[0].series, c.grid_y, options_.grid.period_s);
    if (g.status != signal::GridStatus::ok) continue;
    const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(g.input.data(), static_cast<Eigen::Index>(g.input.size()));
    const Eigen::VectorXd y =
        Eigen::Map<const Eigen::VectorXd>(g.output.data(), static_cast<Eigen::Index>(g.output.size()));
    FinalModel m;
    m.output = c.output;
    m.column = c.column;
    m.options = final_options();
    m.model = identification::fit_fir(u, y, m.options);
    // A session too short for the order (fit_fir wants N - n samples of residual) has no
    // whole-session model.
    if (m.model.status == identification::FitStatus::failed) continue;
    m.software = options_.software;
    r.models.push_back(std::move(m));
  }
  return r;
}

}  // namespace physiod::daemon::session
