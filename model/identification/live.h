// Live (streaming) kernel-regularised FIR identification at the 1-s grid: an explicit
// state machine fed one sample (u, y) at a time (METHOD.md section 2, "Online
// identification"; Prando, Romeres and Chiuso 2016, "Online identification of time-varying
// systems: a Bayesian approach", CDC 2016).
//
// What it keeps: the compressed problem of regression.h (Chen and Ljung 2013) under
// exponential forgetting. R = [[R1, r2], [0, r3]] ((n+1) x (n+1), upper triangular) is the
// triangular factor of [Phi Y] with row t weighted by sqrt(f^(T-t)), f = 1 - 1/W:
//   per sample, R <- sqrt(f) R, then the new row [phi_t, y_t] is rotated in by n + 1 Givens
//   rotations (Golub and Van Loan, 4th ed., 6.5.3), and n_samples <- f n_samples + 1
//   (the effective sample count sum_k f^k, tending to W).
// R^T R = sum_t f^(T-t) [phi_t y_t]^T [phi_t y_t], so every figure of marginal_likelihood.h
// and tuning.h applies unchanged to the forgotten data. (Constant mode: the row is
// [1, phi_t, y_t] and R is (n+2) x (n+2); see Offsets.)
//
// Windows (LiveFirOptions::window):
//   exponential  as above: every row keeps the weight f^(T-t) > 0.
//   sliding      the factor is that of the rows of the last W sample times, each weighted 1
//                (f = 1). Per sample the new row is rotated in as above, then the row of
//                the sample time that left the window is removed by a downdate of the
//                factor: R'^T R' = R^T R - x x^T, with a solved from R^T a = x and the
//                rotations that take [a; sqrt(1 - |a|^2)] to e_(m+1) applied to [R; 0]
//                (LINPACK dchdd, Dongarra et al. 1979, ch. 10; Golub and Van Loan, 4th ed.,
//                6.5.4). The window's rows are kept as they entered (W x (n + 2) doubles)
//                because the downdate needs them, and the factor is made again from them
//                (W rotations in time order, the O(W n^2) of one batch compression) every
//                W samples and whenever a downdate finds R^T R - x x^T not positive
//                definite to rounding (|a| >= 1), so that rounding cannot build up.
//                Why both: exponential forgetting never drops a row, so a stretch of data
//                far from the model's line keeps pulling it for many W (Offsets below);
//                a sliding window describes the last W s alone, the figure a live model of
//                "the last minutes" is read as, at twice the per-sample cost of rotations
//                (the downdate) and the ring's memory. n_samples is then the rows held.
//
// Offsets (LiveFirOptions::offset, the same two as fit_fir, METHOD.md "Offsets"):
//   baseline  the mean of the first K samples of u and y is subtracted (the rest
//             baseline); the FIR is anchored there for the whole session.
//   constant  an unregularised constant term, estimated on the forgotten data: the factor
//             is that of [1 Phi Y] ((n+2) x (n+2)), the column of ones first. Its first row
//             [rho0, rho1^T, rhoy] holds the constant, its trailing (n+1) x (n+1) block is
//             the triangular factor of [Phi Y] with the forgotten weighted mean projected
//             out (partitioned QR: Q = [q0 Q1], q0 the weighted ones vector normalised, so
//             the block is the factor of (I - q0 q0^T) W^1/2 [Phi Y]; Golub and Van Loan,
//             4th ed., 5.2 and 6.5.3). Every figure of marginal_likelihood.h is computed on
//             that block with N -> N - 1 (effective N): with a flat prior on the constant
//             (the limit of N(0, s^2), s -> inf) the marginal likelihood of y is the
//             restricted likelihood of the error contrasts (Patterson and Thompson 1971,
//             Biometrika 58(3); Harville 1974, Biometrika 61(2)), up to -log(1^T W 1), a
//             term free of the hyperparameters. This is what fit_fir does with offset =
//             constant (fir.h): at f = 1 the two factors agree to rounding. Why this and
//             not exponentially forgotten means of u and y subtracted as they arrive: a
//             row centred on the running mean at its own time stays centred on a stale
//             mean once it has entered the factor, so the factor would be that of no batch
//             problem, and centring u does not centre the lagged columns of Phi at the
//             window's start. The ones column projects the CURRENT weighted mean of every
//             column out of every row, for O(n) more work per sample.
//             Why it matters (tests/daemon/live_identification_test.cpp): a response
//             nonlinear in the input code (the virtual athlete's rest 1.3 MET, descent 3.5,
//             ascent 8.8 for codes 0, 1, 2) is fitted by a line through the rest baseline
//             in baseline mode, a compromise of the rest-to-exercise and descent-to-ascent
//             slopes; with the constant on the forgotten data, the line becomes the one of
//             the levels the window holds, but only once the old rows are forgotten far
//             below (noise / misfit)^2: a window of codes 1 and 2 alone tells the constant
//             and sum(theta) apart through its transients only, so a few rest rows of small
//             weight still pin the constant (tests/model/live_fir_test.cpp,
//             ConstantOffsetRecoversTheRecentStepOfANonlinearResponse: 28 % low 2 W after
//             the rest, within 5 % from 4 W). A sliding window drops them at once, W
//             samples later (Windows above).
//             No baseline is collected: the state machine starts in warming_up, with raw u
//             and y (the ones column absorbs any level, and the hold prewindow is the first
//             input, as fit_fir's on the raw record).
//
// Input map (LiveFirOptions::input_map):
//   linear           the FIR sees u - u_b, as fit_fir.
//   baseline_offset  a Hammerstein model with one parameter: an input away from the
//                    baseline's level enters as u - u_b - delta (fir_input(), fir.h), i.e.
//                    the baseline level sits delta input units above where the line
//                    through the other levels puts it, with the same dynamics from every
//                    level. Why: the virtual athlete's rest (1.3 MET) is not on the line of
//                    descent (3.5) and ascent (8.8) through codes 1 and 2; a linear FIR
//                    anchored at the rest fits a compromise of the two slopes (a gain 36 %
//                    below the descent-to-ascent step, tests/daemon/live_identification_test.cpp),
//                    and a constant in place of the anchor leaves the level to the
//                    transients. With delta the rest anchors the level and the gain is the
//                    step between the exercise levels. phi(delta) = phi_u - delta phi_m is
//                    linear in delta (phi_m: the lagged indicators of "away from the
//                    baseline level"), so the factor kept is that of [phi_u, phi_m, y]
//                    ((2n+1) x (2n+1), the same rotations and forgetting), and the problem
//                    of any delta is the triangular factor of R [I; -delta I] (+ the y
//                    column) by one Householder QR, O(n^3) (Golub and Van Loan, 4th ed.,
//                    5.2). delta maximises the marginal likelihood at the current
//                    hyperparameters (a profile in delta, golden-section search: a grid
//                    of the whole range [input_offset_min, input_offset_max] the first
//                    time, then +-input_offset_step around the last value every
//                    input_offset_period samples; between them the per-sample
//                    hyperparameter steps run on the problem of the current delta: a
//                    coordinate ascent). Baseline offset and the exponential window only
//                    (validate()): a free constant would take the place of the anchor,
//                    and the sliding window's ring would hold rows twice as long.
//
// States (LiveState):
//   collecting_baseline  (baseline mode only) the first K samples (option, default 60) are buffered; their mean
//                        input and output are the rest baseline (METHOD.md, offsets).
//                        Once K samples are in, the baseline is subtracted from them and
//                        they are rotated into the factor in time order, with their
//                        forgetting weights: the live factor is then exactly the batch
//                        factor of fit_fir (offset = baseline) on the same record.
//   warming_up           samples are absorbed; no estimate yet. When the warm-up count is
//                        reached (default 2n samples used) and the least-squares noise
//                        variance exists (effective N > n), the hyperparameters are tuned
//                        once by the batch marginal likelihood (tune() of tuning.h).
//   tracking             after each sample, ONE warm-started quasi-Newton step of the
//                        marginal likelihood in the z coordinates of tuning.h (Prando et al.
//                        2016 take one gradient step per update), for ONE evaluation of the
//                        cost and its gradient per sample. The step proposed after sample t
//                        is evaluated at sample t + 1, at the trial point z + s, and judged
//                        there by the trapezoid rule along s:
//                          J(z + s) - J(z) ~ (g(z) + g(z + s))^T s / 2
//                        (exact for a quadratic J; g(z) is one sample older, an O(1/W)
//                        difference). Not uphill: accepted, the trust radius doubles (up
//                        to max_step_z). Uphill: refused, z is kept and the radius halves.
//                        Either way (s, g(z + s) - g(z)) updates a BFGS inverse Hessian,
//                        which starts from the inverse of a finite-difference Hessian at
//                        the batch optimum.
//
// Cost per sample (n = order, p = number of hyperparameters, 2 to 4):
//   collecting_baseline: O(1), except the K-th sample: K row updates, O(K n^2).
//   warming_up: O(n^2) (the scaling and Givens rotations, (n+1)^2 multiply-adds each;
//     (n+2)^2 in constant mode),
//     except the sample that ends it: the batch tune (tens of O(n^3) evaluations) plus
//     p + 1 gradient evaluations for the starting inverse Hessian.
//   tracking with ML re-tuning: O(n^2) for the factor, plus one ml_cost_gradient (about
//     7 n^3 / 3 flops, marginal_likelihood.h), which also gives theta at the trial point.
//     With fixed hyperparameters: O(n^2).
//   input map baseline_offset: the rotations on (2n+1)^2 (4 times the linear map's), one
//     Householder QR per sample for the current delta's problem (about 2 (n+1)^2 (2n+1)
//     flops, as much again as the step), and per search of delta some 15 evaluations (a
//     QR and an evaluate() each; 33 for a whole-range search). Measured on a session:
//     5.6 times the linear map's CPU (bench/session_cost_study.cpp, README).
//   snapshot(): free after an accepted step when no sd is asked for; otherwise one
//     evaluate(), O(n^3) (with sd and dof: the posterior covariance diagonal, O(n^3) more).
//
// Units: one sample per sample_time_s (1 s); u and y in their channel units (e.g. phase code,
// ml/min); theta in output units per input unit per sample; W and n in samples.
//
// Pure: Eigen and the standard library only; no I/O, no clock, no threads.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/identification/fir.h"
#include "model/identification/kernel.h"
#include "model/identification/marginal_likelihood.h"
#include "model/identification/regression.h"
#include "model/identification/tuning.h"

namespace physiod::identification {

// How old rows leave the problem (header, Windows).
enum class LiveWindow {
  exponential,  // row t weighted f^(T-t), f = 1 - 1/W: old rows fade but never leave
  sliding,      // the last W sample times weighted 1, every older row removed exactly
};
std::string_view to_string(LiveWindow w);

// How the input enters the FIR (header, Input map).
enum class InputMap {
  linear,           // u - u_b
  baseline_offset,  // u - u_b - delta away from the baseline's level; delta by marginal likelihood
};
std::string_view to_string(InputMap m);

struct LiveFirOptions {
  KernelKind kernel = KernelKind::ss;
  int order = 100;                       // n, samples
  // Window W (samples): the effective window of exponential forgetting (f = 1 - 1/W;
  // +infinity: no forgetting, f = 1), or the sliding window's length (finite; rounded to
  // whole samples). Must be >= 2n (METHOD.md: the window must stay well above n).
  double window_samples = 600.0;
  LiveWindow window = LiveWindow::exponential;
  InputMap input_map = InputMap::linear;  // see the header comment (Input map)
  // baseline_offset: the range of delta (input units) and its re-estimation.
  double input_offset_min = -1.0, input_offset_max = 0.9;
  int input_offset_period = 30;           // samples between two searches of delta
  double input_offset_step = 0.2;         // half-width of the search around the last delta
  OffsetMode offset = OffsetMode::baseline;  // see the header comment (Offsets)
  int baseline_samples = 60;             // K: rest samples whose mean is the offset (baseline mode)
  // Samples used (baseline included) before the first batch tune; 0: 2n. Must exceed n.
  int warmup_samples = 0;
  Prewindow prewindow = Prewindow::hold;
  // tune.tuning: ml (batch tune, then one step per sample) or fixed (kernel_params kept).
  // tune.noise: sigma^2 by least squares from the forgotten factor, or joint. tune.max_iterations:
  // the batch tune's.
  TuneOptions tune;
  bool retune = true;                    // ml: one step per sample; false: the batch tune is kept
  KernelParams kernel_params{1.0, 0.987, 0.0};  // fixed tuning: the values used
  std::optional<double> sigma2;          // fixed noise variance (output units^2); default least squares
  double max_step_z = 0.5;               // largest trust radius of the per-sample step in z
  double sample_time_s = 1.0;
};

// Empty when the options are usable, else why not (one message, the first problem found).
std::string validate(const LiveFirOptions& o);

enum class LiveState { collecting_baseline, warming_up, tracking };
std::string_view to_string(LiveState s);

// What feed() did with a sample.
enum class FeedStatus {
  used,            // absorbed into the factor (or buffered for the baseline)
  output_missing,  // y not finite: the input entered the regressor, the row did not (it ages, weight 0)
  input_held,      // u not finite: the previous input was held (zero-order hold, DESIGN.md CSV rule)
  refused,         // not finite while the baseline is collected, or no input to hold yet
};
std::string_view to_string(FeedStatus s);

struct LiveCounters {
  long samples_fed = 0;        // every call of feed()
  long samples_used = 0;       // rows in the factor (baseline rows included)
  long samples_refused = 0;
  long outputs_missing = 0;
  long inputs_held = 0;
  long steps = 0;              // per-sample re-tuning steps judged
  long steps_accepted = 0;     // the others were refused, each halving the trust radius
  long evaluations = 0;        // O(n^3) evaluations spent by feed() (batch tune included)
  long rows_removed = 0;       // sliding window: rows downdated out of the factor
  long factor_rebuilds = 0;    // sliding window: factors made again from the window's rows
  long offset_searches = 0;    // baseline_offset: searches of delta (their evaluations counted above)
};

// The current estimate (the forgotten data's figures).
struct LiveEstimate {
  bool available = false;      // false before tracking
  std::string message;
  Hyper hyper;
  Eigen::VectorXd theta;       // impulse response g(1..n), output units per input unit per sample
  Eigen::VectorXd theta_sd;    // posterior sd; only with_sd
  Eigen::VectorXd step_response;  // cumulative sum of theta
  double gain = 0.0;           // sum of theta
  // offset = constant: the constant term c0 (output units), y_hat = c0 + Phi theta on the
  // raw input; baseline mode: 0 (the baseline output is the level).
  double intercept = 0.0;
  double neg2_log_marglik = 0.0;
  double rss = 0.0;            // forgotten residual sum of squares, output units^2
  double fit = 0.0;            // seed eq. 4.12 on the forgotten data: 1 - sqrt(RSS / forgotten |y - mean y|^2)
                               // (constant mode: RSS with the constant, the mean the weighted one)
  double dof = 0.0;            // only with_sd
  double n_samples = 0.0;      // effective sample count
  FactorStatus factor = FactorStatus::cholesky;
};

struct LiveFirCreated;

class LiveFir {
 public:
  // The only way to build one: refused options give no object (see validate()).
  static LiveFirCreated create(const LiveFirOptions& options);

  FeedStatus feed(double u, double y);

  LiveState state() const { return state_; }
  const LiveCounters& counters() const { return counters_; }
  // Whether the step judged at the last sample was accepted (hyper() then moved).
  bool last_step_accepted() const { return last_step_accepted_; }
  const std::string& message() const { return message_; }  // the batch tune's report, or a failure
  const LiveFirOptions& options() const { return options_; }
  double forgetting() const { return f_; }
  double baseline_input() const { return baseline_u_; }   // 0 in constant mode
  double baseline_output() const { return baseline_y_; }  // 0 in constant mode (see intercept)
  double input_offset() const { return delta_; }          // delta; 0 with the linear map

  // The compressed forgotten problem (copied out of the factor, O(n^2)); constant mode:
  // the block with the constant projected out, n_samples the effective N - 1.
  QrData qr_data() const;
  // The current hyperparameters (sigma^2 as used by the last update).
  const Hyper& hyper() const { return hyper_; }

  // The current estimate; with_sd adds the posterior sd and dof (O(n^3)).
  LiveEstimate snapshot(bool with_sd = false) const;
  // The same as a FirModel (fir.h), to be shown like a batch model. n_samples is the
  // effective count rounded; fit is on the forgotten data.
  FirModel fir_model(bool with_sd = false) const;

 private:
  explicit LiveFir(const LiveFirOptions& options);
  void absorb(double u, double y);  // u, y baseline-subtracted (raw in constant mode); y NaN: the row is skipped
  void rotate_in(double* x);        // Givens rotations of the row x (length m) into sqrt(f) R; x is overwritten
  bool downdate(const double* x);   // R^T R - x x^T, refactored in place (LINPACK dchdd); false: not positive
  void slide();                     // sliding window: the row that left is removed; periodic exact rebuild
  void rebuild();                   // the factor made again from the window's rows, in time order
  void start_tracking();
  void start_tracking_steps(const QrData& d);  // the starting inverse Hessian and first step, on d
  void step();
  void propose(const Eigen::VectorXd& g);
  void bfgs_update(const Eigen::VectorXd& s, const Eigen::VectorXd& y);
  double sigma2_now(const QrData& d) const;  // user value, joint z value, or least squares of d (floored)
  QrData problem(double delta) const;        // the compressed problem of the map delta (qr_data of the current)
  void search_offset(double lo, double hi, int grid);  // delta by the profile marginal likelihood
  // search_offset's grid over the whole range: 20 points, 0.1 input units apart on the default range.
  static constexpr int kWholeRange = 20;

  LiveFirOptions options_;
  int n_ = 0;
  int p0_ = 0;                               // offset columns before Phi: 1 in constant mode, else 0
  int nm_ = 0;                               // indicator columns after Phi: n with baseline_offset, else 0
  int m_ = 0;                                // columns of the factor: p0 + n + nm + 1
  double delta_ = 0.0;                       // the input map's offset (Input map)
  long next_offset_search_at_ = 0;           // samples used at which delta is searched again
  int warmup_ = 0;
  long next_tune_at_ = 0;                    // samples used at which the batch tune is (re)tried
  double f_ = 1.0, sqrt_f_ = 1.0;
  LiveState state_ = LiveState::collecting_baseline;
  LiveCounters counters_;
  std::string message_;

  std::vector<double> buffer_u_, buffer_y_;  // the baseline samples
  double baseline_u_ = 0.0, baseline_y_ = 0.0;
  double last_u_ = 0.0;                      // raw, for holding a missing input
  bool have_u_ = false;

  // Row-major so that each Givens rotation runs along contiguous rows.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> R_;
  Eigen::VectorXd reg_;                      // phi_t = [u(t-1), ..., u(t-n)], baseline-subtracted;
                                             // baseline_offset: then [m(t-1), ..., m(t-n)], m = away from the baseline level
  Eigen::VectorXd row_;                      // work row [1 (constant mode), phi_t, y_t]
  double n_eff_ = 0.0;
  double sum_y_ = 0.0, sum_yy_ = 0.0;        // forgotten sums of y (for the fit figure)

  // Sliding window: the rows [1, phi_t, y_t] of the last W sample times as they entered
  // (a ring, row-major, W x m), whether each slot holds a row (a missing output does not),
  // the next slot to write, the slots filled, and the slots written since the last rebuild.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> ring_;
  std::vector<char> ring_has_row_;
  long window_slots_ = 0;
  long ring_head_ = 0, ring_filled_ = 0, since_rebuild_ = 0;
  Eigen::VectorXd work_;                     // downdate's solution vector and the row being rotated

  Hyper hyper_;
  Eigen::VectorXd z_;                        // ml: the accepted point (hyper_)
  Eigen::VectorXd g_;                        // the gradient at z_ (when it was evaluated)
  Eigen::MatrixXd H_;                        // inverse Hessian estimate in z
  Eigen::VectorXd s_;                        // the pending step: evaluated at z_ + s_ next sample
  double radius_ = 0.0;                      // trust radius of the step, in z
  bool last_step_accepted_ = false;
  std::optional<Evaluation> cached_;         // the evaluation at hyper_ on the current data, if known
};

struct LiveFirCreated {
  std::optional<LiveFir> estimator;  // empty when the options are refused
  std::string message;               // why refused
};

}  // namespace physiod::identification
