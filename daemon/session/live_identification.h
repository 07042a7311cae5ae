// Live identification of a session (DESIGN.md data flow; issue 14): for each output,
// VO2 and VCO2 in ml/min (the models per kg when the athlete's mass is known), the chain
//   online breath cleaning (model/signal/online_breath_filter.h; an outlier is judged,
//   stored with its verdict, and not fed on)
//   -> the 1-s grid (model/signal/streaming_resampler.h, one breath late)
//   -> LiveFir (model/identification/live.h), input the phase code held on the same grid
//      (PhaseHold; level keeps the code of the flight it follows, identification_input()
//      of model/common/exercise_phase.h, so the number 3 never enters a model),
// and a snapshot of each estimate every snapshot_period_samples grid points once it
// tracks. One object per session: a new session starts from nothing.
//
// At the session's end: the session's grid as a session CSV (DESIGN.md contract; the
// columns phase, vo2_ml_min, vco2_ml_min, and their _kg twins when the mass is known; a
// grid point over a gap has no cell), and per output the whole-session batch model, fitted
// from that CSV's channels exactly as `physio fit --csv` fits them (grid_input_output then
// fit_fir, with the options recorded beside the model), so that physio fit on the CSV
// gives the same numbers.
//
// The live options (kLiveFirDefaults below) and why:
//   order n = 150 s: the FIR must cover TD + 4 tau of VO2 on-kinetics, up to about
//     20 + 4 x 30 = 140 s for an untrained adult on stairs (METHOD.md section 2; phase II
//     tau 20-40 s), and VCO2's slower response is still mostly inside it;
//   input map baseline_offset (live.h, Input map), offset baseline: the FIR anchored at
//     the rest baseline (the first 60 grid points, inside the protocol's 150-s rest), and
//     the rest's place on the line of the exercise levels estimated with it, so that the
//     gain is the descent-to-ascent step. Why: the VO2 levels are not linear in the
//     phase code (rest 1.3, descent 3.5, ascent 8.8 MET in the Compendium values the
//     virtual athlete uses): a linear FIR anchored at rest keeps a compromise of the two
//     slopes (-36 %), and one with its own constant in place of the anchor (the class
//     used before) leaves the level to the transients of 50-70-s bouts (-41 % to -39 %
//     at the session's end; tests/daemon/live_identification_test.cpp). The offset is
//     searched every 10 grid points (+-0.2 around the last, the whole range [-1, 0.9]
//     when the search ends on an edge): the range allows a rest-to-descent step from 0.1
//     to 2 times the descent-to-ascent one;
//   window: no forgetting (W = infinity, f = 1): the live model is the recursive fit of
//     the session so far. The map's offset is set by the rests, at the start and in the
//     recovery, and a window forgets the first: at the session's end (after the
//     recovery) the gain's scatter over the virtual athlete's seeds 11 to 16 was
//     -12 % to +14 % with W = 400, -10 % to +13 % with 600, -11 % to +12 % with 800 and
//     -9 % to +9 % without forgetting (measured once each, searches every 30 samples). A
//     14-minute session in the 60-80 % HRmax zone is taken as one time-invariant system:
//     the VO2 slow component that would make it drift belongs to exercise above the lactate
//     threshold, which the zone is meant to stay below;
//   warm-up 250 samples: the first estimate comes 250 grid points after the first
//     breath, i.e. before minute 5 of the session, as the issue asks (the warm-up must
//     end after the rest: a tune on a constant input starts the steps from a degenerate
//     optimum);
//   kernel ss (stable spline), ML-tuned once at the end of the warm-up, then one step per
//     sample (live.h). The whole-session batch model is the linear FIR of physio fit
//     (final_options()), reproduced by physio fit with the recorded options.
// Pure of I/O and clock; the pipeline's thread only.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "model/common/exercise_phase.h"
#include "model/identification/fir.h"
#include "model/identification/live.h"
#include "model/signal/breath_record.h"
#include "model/signal/online_breath_filter.h"
#include "model/signal/session_csv.h"
#include "model/signal/streaming_resampler.h"

namespace physiod::daemon::session {

enum class LiveOutput { vo2, vco2 };

struct LiveIdentificationOptions {
  identification::LiveFirOptions fir = kLiveFirDefaults();
  signal::OnlineBreathFilterOptions cleaning;  // its defaults: chosen in its test (15 breaths, k 4)
  signal::StreamingResamplerOptions grid;      // 1 s, NaN over gaps above 20 s
  int snapshot_period_samples = 5;             // a model frame every 5 s per output
  std::optional<double> mass_kg;               // outputs per kg when known
  std::string software;                        // "physiod x.y.z", written into every model

  static identification::LiveFirOptions kLiveFirDefaults() {
    identification::LiveFirOptions o;
    o.order = 150;
    o.window_samples = HUGE_VAL;
    o.window = identification::LiveWindow::exponential;
    o.warmup_samples = 250;
    o.offset = identification::OffsetMode::baseline;
    o.input_map = identification::InputMap::baseline_offset;
    o.input_offset_period = 10;
    o.input_offset_step = 0.2;
    return o;
  }
};

// One output's estimate at a grid point.
struct LiveSnapshot {
  LiveOutput output = LiveOutput::vo2;
  std::string column;  // the session CSV column identified: "vo2_ml_min" or "vo2_ml_min_kg", ...
  double t_s = 0.0;    // the grid point's session time
  identification::LiveState state = identification::LiveState::collecting_baseline;
  identification::LiveCounters counters;
  identification::FirModel model;  // the estimate, with its posterior sd
  std::string software;            // the options'
};

// A whole-session model, and the `physio fit` options that reproduce it from the
// session's grid CSV.
struct FinalModel {
  LiveOutput output = LiveOutput::vo2;
  std::string column;
  identification::FirModel model;
  identification::FirOptions options;
  std::string software;
};

// What a session leaves when it ends (none for a session without live identification).
struct SessionResults {
  std::string grid_csv;  // empty when the grid has no point
  std::vector<FinalModel> models;
};

// A breath's cleaning verdicts, per output (none when the breath lacks the value).
struct BreathCleaning {
  std::optional<signal::BreathJudgement> vo2, vco2;
  bool outlier() const;  // either judged an outlier
};

struct LiveIdentificationCreated;

class LiveIdentification {
 public:
  static LiveIdentificationCreated create(const LiveIdentificationOptions& options);

  // The detector's phase from t_s on (session time, s).
  void phase(double t_s, ExercisePhase p);
  // A breath at its receive time t_s: its verdicts; the snapshots its grid points made.
  BreathCleaning breath(double t_s, const signal::BreathRecord& b, std::vector<LiveSnapshot>& snapshots);

  // The session's end: its grid CSV and whole-session models (O(n^3) per fit: seconds).
  SessionResults finish() const;

  // The batch fit's options: the live model's kernel, order and baseline.
  identification::FirOptions final_options() const;

  const LiveIdentificationOptions& options() const { return options_; }

 private:
  struct Channel {
    LiveOutput output;
    std::string column;
    signal::OnlineBreathFilter filter;
    signal::StreamingResampler grid;
    signal::PhaseHold input;
    identification::LiveFir fir;
    signal::Series grid_u, grid_y;  // the grid points fed (y: those with a value)
  };
  explicit LiveIdentification(const LiveIdentificationOptions& options, std::vector<Channel> channels);
  std::optional<signal::BreathJudgement> feed(Channel& c, double t_s, std::optional<double> value,
                                              std::vector<LiveSnapshot>& snapshots);

  LiveIdentificationOptions options_;
  std::vector<Channel> channels_;
  int input_code_ = 0;               // the identification input in force (rest's 0 at the start)
  double last_change_t_s_ = -1.0;    // the hold's last change (the start's: before t = 0)
};

struct LiveIdentificationCreated {
  std::optional<LiveIdentification> identification;  // empty when the options are refused
  std::string message;                               // why refused
};

}  // namespace physiod::daemon::session
