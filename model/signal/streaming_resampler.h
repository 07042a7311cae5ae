// Causal 1-s resampling of a live breath-by-breath channel (issue 14: accepted breaths ->
// this -> the LiveFir of model/identification/live.h), and the zero-order hold of the
// input (the phase code) onto the same grid.
//
// StreamingResampler: the grid is t_k = k * period_s (k an integer, 0 = session start).
// Each grid point t_k with t_a < t_k <= t_b, for consecutive breaths a, b, gets
//   w = (t_k - t_a) / (t_b - t_a),  y_k = (1 - w) y_a + w y_b,
// the formula and the operations of interpolate_linear (resample.h), so the two give the
// same bits on the grid points between the first and the last breath. A point is emitted
// when breath b arrives: the latency is one breath. Grid points before the first breath
// are not emitted (a grid point exactly at the first breath is, with its value).
// A gap t_b - t_a > max_gap_s emits its inner points with y = NaN (the point at t_b, if
// any, gets y_b): the grid stays regular, and the LiveFir takes a NaN output as a row
// skipped (its regressor still ages). The default 20 s: breath intervals are 2 to 6 s at
// rest and shorter in exercise, so 20 s is several missing breaths (an analyser dropout,
// a run of flagged outliers); a straight line over it would be made-up data over most of
// a VO2 time constant (tau 20 to 40 s).
//
// PhaseHold: the input code in force at a grid point is that of the last change at or
// before it (hold_previous of resample.h, the DESIGN.md CSV rule for inputs); before the
// first change, the first change's code (the subject is at rest before the record).
//
// Pure: value types; no I/O, no clock. Times in seconds, values in the channel's unit.
#pragma once

#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace physiod::signal {

struct StreamingResamplerOptions {
  double period_s = 1.0;   // grid step, > 0
  double max_gap_s = 20.0; // > 0; +infinity: every gap is interpolated
};

// Empty when the options are usable, else the first problem found.
std::string validate(const StreamingResamplerOptions& o);

struct GridPoint {
  long index = 0;      // k
  double t_s = 0.0;    // k * period_s
  double value = 0.0;  // NaN inside a gap longer than max_gap_s
};

enum class ResampleFeedStatus {
  used,     // the breath is the new right end; its points (maybe none) are in `points`
  refused,  // time or value not finite, or time not after the previous breath: ignored
};

struct ResampleFeed {
  ResampleFeedStatus status = ResampleFeedStatus::used;
  std::string message;            // why refused
  std::vector<GridPoint> points;  // in increasing k
};

struct StreamingResamplerCreated;

class StreamingResampler {
 public:
  // The only way to build one: refused options give no object (see validate()).
  static StreamingResamplerCreated create(const StreamingResamplerOptions& options);

  // One breath (t_s: session time, s), after the previous one.
  ResampleFeed feed(double t_s, double value);

  const StreamingResamplerOptions& options() const { return options_; }
  // The index of the next grid point to be emitted (none before the first breath).
  std::optional<long> next_index() const { return last_ ? std::optional<long>(next_k_) : std::nullopt; }

 private:
  explicit StreamingResampler(const StreamingResamplerOptions& options) : options_(options) {}
  double grid_t(long k) const { return static_cast<double>(k) * options_.period_s; }

  StreamingResamplerOptions options_;
  struct Breath {
    double t_s, value;
  };
  std::optional<Breath> last_;
  long next_k_ = 0;
};

struct StreamingResamplerCreated {
  std::optional<StreamingResampler> resampler;  // empty when the options are refused
  std::string message;                          // why refused
};

// The zero-order hold of an input event stream. Changes come in increasing time; queries
// come in non-decreasing time and may lag the changes (the grid points come one breath
// late). Memory: the changes after the last query.
class PhaseHold {
 public:
  // A change of the code at t_s. False (and ignored) when t_s or code is not finite or
  // t_s is not after the previous change.
  bool change(double t_s, double code);
  // The code in force at t_s; NaN before any change is known or when t_s is before the
  // previous query (the history before it is gone).
  double at(double t_s);

 private:
  struct Change {
    double t_s, code;
  };
  std::deque<Change> changes_;  // front: the one in force at the last query; then later ones
  std::optional<double> last_change_t_s_;
  std::optional<double> last_query_t_s_;
};

}  // namespace physiod::signal
