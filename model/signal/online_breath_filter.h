// Causal outlier flagging of a live breath-by-breath channel (issue 14: the live
// pipeline's breath cleaning, before the 1-s resampler and the LiveFir): each breath is
// judged against the median and the scaled MAD of the breaths before it, never of itself
// nor of later ones, so the verdict is known the moment the breath arrives.
//
// Rule, for breath i with the window W_i = the last `window` finite breaths before it:
//   m_i = median(W_i) (or, with BandCentre::trend, the repeated-median line of W_i at t_i),
//   MAD_i = median(|r_a|, a in W_i), r_a = x_a - m_i (trend: x_a's residual about the line),
//   s_i = max(1.4826 MAD_i, floor_relative |m_i|, floor_absolute)
//   accepted when m_i - k s_i <= x_i <= m_i + k s_i (a breath on the edge stays).
// 1.4826 = 1 / Phi^-1(3/4) makes the scaled MAD a consistent estimator of the SD of normal
// noise (Hampel 1974; Rousseeuw and Croux 1993), so k is in SD units as the offline rules'
// k are (breath_cleaning.h: Lamarra's mean +- 4 SD; transition_cleaning.h: a 0.95 band,
// about +- 2 SD).
//
// The window holds every finite breath, the flagged ones included: a window of the
// accepted breaths only would never see a new level, and after a sustained step (rest to
// exercise) it would reject every breath for the rest of the session. With the raw breaths
// the median moves to the new level once it holds half the window, so a step is accepted
// after about window / 2 breaths, while an isolated outlier moves the median by at most
// one rank (the median's breakdown point is 50 %).
//
// The defaults (median, window 15, k 4, min_count 8) were chosen against the offline
// cleaning of `physio kinetics` on whippr's example_cosmed record and against outliers
// injected into the virtual athlete (tests/model/online_breath_filter_test.cpp has the
// sweep's reasons and asserts the agreement). min_count 8: a scaled MAD from fewer breaths
// is too noisy a scale (its efficiency at the normal is 37 %, Rousseeuw and Croux 1993).
// Known limit: the median lags a steep rise (rest to stair ascent), whose first breaths can
// be flagged; the resampler then interpolates over them.
//
// Pure: a value type; no I/O, no clock. Times in seconds, values in the channel's unit.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace physiod::signal {

// The centre m_i of the band.
enum class BandCentre {
  median,  // the window's median (a level: lags a transient)
  // The repeated-median line of the window (Siegel 1982) at t_i: a robust local trend,
  // extrapolated one breath, so that the rise after a step is followed (Davies, Fried and
  // Gather 2004, "Robust signal extraction for on-line monitoring data", J Stat Plan
  // Inference 122:65-78, for intensive-care monitoring). O(window^2) per breath.
  trend,
};
std::string_view to_string(BandCentre c);

struct OnlineBreathFilterOptions {
  BandCentre centre = BandCentre::median;
  int window = 15;               // breaths before the judged one (>= min_count)
  double k = 4.0;                // band half-width in scaled-MAD units (SD units), > 0
  int min_count = 8;             // breaths in the window before any is judged (>= 3)
  // Floors of the scale s_i, so that a constant or quantised series (a scaled MAD of 0)
  // does not reject every breath that differs: a fraction of |median| (dimensionless) and
  // an absolute value (the channel's unit). Both >= 0.
  double floor_relative = 0.02;
  double floor_absolute = 0.0;
};

// Empty when the options are usable, else the first problem found.
std::string validate(const OnlineBreathFilterOptions& o);

enum class BreathVerdict {
  accepted,    // inside the band: goes on to the resampler
  outlier,     // outside it: stored with the band, not fed to the model
  warming_up,  // fewer than min_count breaths in the window: passed on unjudged
  bad_input,   // time or value not finite, or time not after the previous breath: ignored
};
std::string_view to_string(BreathVerdict v);

struct BreathJudgement {
  BreathVerdict verdict = BreathVerdict::warming_up;
  double centre = 0.0;  // m_i (the median, or the trend at t_i); with lo, hi and scale: 0 while warming up or on bad input
  double scale = 0.0;   // s_i
  double lo = 0.0;      // m_i - k s_i
  double hi = 0.0;      // m_i + k s_i
  std::size_t window_count = 0;  // breaths the judgement used
  std::string reason;
};

struct OnlineBreathFilterCreated;

class OnlineBreathFilter {
 public:
  // The only way to build one: refused options give no object (see validate()).
  static OnlineBreathFilterCreated create(const OnlineBreathFilterOptions& options);

  // Judges one breath (t_s: session time, s), then adds it to the window unless bad_input.
  // O(window) per breath.
  BreathJudgement feed(double t_s, double value);

  const OnlineBreathFilterOptions& options() const { return options_; }
  std::size_t window_count() const { return count_; }

 private:
  explicit OnlineBreathFilter(const OnlineBreathFilterOptions& options);

  OnlineBreathFilterOptions options_;
  std::vector<double> ring_;    // the window's values, oldest overwritten first
  std::vector<double> ring_t_;  // and their times
  std::size_t next_ = 0;        // where the next breath goes in ring_
  std::size_t count_ = 0;       // breaths in ring_
  std::optional<double> last_t_s_;
  std::vector<double> work_, slopes_;  // scratch for the medians
};

struct OnlineBreathFilterCreated {
  std::optional<OnlineBreathFilter> filter;  // empty when the options are refused
  std::string message;                       // why refused
};

}  // namespace physiod::signal
