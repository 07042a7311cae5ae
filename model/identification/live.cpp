// Live FIR identification: the forgotten QR factor updated by Givens rotations and one
// warm-started marginal-likelihood step per sample (METHOD.md section 2, online
// identification; Prando, Romeres and Chiuso 2016).
#include "model/identification/live.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace physiod::identification {

std::string_view to_string(LiveState s) {
  switch (s) {
    case LiveState::collecting_baseline: return "collecting_baseline";
    case LiveState::warming_up: return "warming_up";
    case LiveState::tracking: return "tracking";
  }
  return "?";
}

std::string_view to_string(FeedStatus s) {
  switch (s) {
    case FeedStatus::used: return "used";
    case FeedStatus::output_missing: return "output_missing";
    case FeedStatus::input_held: return "input_held";
    case FeedStatus::refused: return "refused";
  }
  return "?";
}

std::string_view to_string(InputMap m) {
  switch (m) {
    case InputMap::linear: return "linear";
    case InputMap::baseline_offset: return "baseline_offset";
  }
  return "?";
}

std::string_view to_string(LiveWindow w) {
  switch (w) {
    case LiveWindow::exponential: return "exponential";
    case LiveWindow::sliding: return "sliding";
  }
  return "?";
}

namespace {

// A downdate whose solution a has |a|^2 this close to 1 removes a row the factor all but
// depends on (R^T R - x x^T singular to rounding): the factor is made again from the
// window's rows instead (a relative 1e-8 of the row's weight in the Gram matrix).
constexpr double kDowndateMargin = 1e-8;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string s = std::to_string(v);
  // std::to_string prints 6 decimals; trim the zeros for messages.
  if (s.find('.') != std::string::npos) {
    s.erase(s.find_last_not_of('0') + 1);
    if (s.back() == '.') s.pop_back();
  }
  return s;
}

}  // namespace

std::string validate(const LiveFirOptions& o) {
  if (o.order < 1) return "order must be at least 1 (got " + std::to_string(o.order) + ")";
  const double two_n = 2.0 * o.order;
  if (std::isnan(o.window_samples) || o.window_samples < two_n)
    return "window_samples W = " + number(o.window_samples) + " is below 2n = " + number(two_n) +
           ": the forgetting window must stay well above the order n = " + std::to_string(o.order) +
           " (METHOD.md, online identification)";
  if (o.window != LiveWindow::exponential && o.window != LiveWindow::sliding)
    return "window must be exponential or sliding";
  if (o.window == LiveWindow::sliding && !std::isfinite(o.window_samples))
    return "a sliding window needs a finite window_samples W (got " + number(o.window_samples) + ")";
  if (o.offset != OffsetMode::baseline && o.offset != OffsetMode::constant) return "offset must be baseline or constant";
  if (o.offset == OffsetMode::baseline && o.baseline_samples < 1)
    return "baseline_samples must be at least 1 (got " + std::to_string(o.baseline_samples) + ")";
  if (o.input_map != InputMap::linear && o.input_map != InputMap::baseline_offset)
    return "input_map must be linear or baseline_offset";
  if (o.input_map == InputMap::baseline_offset) {
    if (o.offset != OffsetMode::baseline || o.window != LiveWindow::exponential)
      return "input_map baseline_offset needs offset baseline and the exponential window (live.h, Input map)";
    if (!(std::isfinite(o.input_offset_min) && std::isfinite(o.input_offset_max) &&
          o.input_offset_min < o.input_offset_max))
      return "input_offset_min must be below input_offset_max, both finite";
    if (o.input_offset_period < 1) return "input_offset_period must be at least 1";
    if (!(o.input_offset_step > 0) || !std::isfinite(o.input_offset_step))
      return "input_offset_step must be positive and finite";
  }
  if (o.warmup_samples < 0 || (o.warmup_samples != 0 && o.warmup_samples <= o.order))
    return "warmup_samples must exceed the order n = " + std::to_string(o.order) + " (got " +
           std::to_string(o.warmup_samples) + "; 0 means 2n)";
  if (o.tune.tuning != Tuning::ml && o.tune.tuning != Tuning::fixed)
    return "live tuning must be ml or fixed (got " + std::string(to_string(o.tune.tuning)) +
           ": only the marginal likelihood has a per-sample gradient step)";
  if (o.tune.tuning == Tuning::ml && o.tune.max_iterations < 1) return "tune.max_iterations must be at least 1";
  const KernelParams& k = o.kernel_params;
  if (!(k.c > 0) || !std::isfinite(k.c)) return "kernel_params.c must be positive and finite";
  if (!(k.lambda > 0 && k.lambda < 1)) return "kernel_params.lambda must lie in (0, 1)";
  if (has_rho(o.kernel) && !(std::abs(k.rho) < 1)) return "kernel_params.rho must lie in (-1, 1)";
  if (o.sigma2 && (!(*o.sigma2 > 0) || !std::isfinite(*o.sigma2))) return "sigma2 must be positive and finite";
  if (o.sigma2 && o.tune.noise == NoiseMode::joint) return "sigma2 given with joint noise estimation: choose one";
  if (!(o.max_step_z > 0) || !std::isfinite(o.max_step_z)) return "max_step_z must be positive and finite";
  if (!(o.sample_time_s > 0) || !std::isfinite(o.sample_time_s)) return "sample_time_s must be positive and finite";
  return {};
}

LiveFirCreated LiveFir::create(const LiveFirOptions& options) {
  LiveFirCreated r;
  r.message = validate(options);
  if (r.message.empty()) r.estimator = LiveFir(options);
  return r;
}

LiveFir::LiveFir(const LiveFirOptions& o)
    : options_(o),
      n_(o.order),
      p0_(o.offset == OffsetMode::constant ? 1 : 0),
      nm_(o.input_map == InputMap::baseline_offset ? o.order : 0),
      m_(p0_ + n_ + nm_ + 1),
      warmup_(o.warmup_samples > 0 ? o.warmup_samples : 2 * o.order) {
  const int m = m_;
  if (o.window == LiveWindow::sliding) {
    f_ = 1.0;  // inside the window every row weighs 1; older rows are removed
    window_slots_ = std::lround(o.window_samples);
    ring_.setZero(window_slots_, m);
    ring_has_row_.assign(static_cast<std::size_t>(window_slots_), 0);
  } else {
    f_ = std::isinf(o.window_samples) ? 1.0 : 1.0 - 1.0 / o.window_samples;
  }
  sqrt_f_ = std::sqrt(f_);
  next_tune_at_ = warmup_;
  R_.setZero(m, m);
  reg_.setZero(n_ + nm_);
  row_.setZero(m);
  work_.setZero(m);
  if (p0_ > 0) {
    // Constant mode: no baseline; the raw samples enter from the first (header, Offsets).
    state_ = LiveState::warming_up;
  } else {
    buffer_u_.reserve(static_cast<std::size_t>(o.baseline_samples));
    buffer_y_.reserve(static_cast<std::size_t>(o.baseline_samples));
  }
  hyper_ = Hyper{o.kernel_params, o.sigma2.value_or(1.0)};
}

FeedStatus LiveFir::feed(double u, double y) {
  ++counters_.samples_fed;
  const bool u_ok = std::isfinite(u), y_ok = std::isfinite(y);
  FeedStatus status = FeedStatus::used;

  if (state_ == LiveState::collecting_baseline) {
    // At rest the input is constant, so dropping a bad sample here does not shift the
    // regressor in any way that matters; it only leaves the baseline mean.
    if (!u_ok || !y_ok) {
      ++counters_.samples_refused;
      return FeedStatus::refused;
    }
    buffer_u_.push_back(u);
    buffer_y_.push_back(y);
    last_u_ = u;
    have_u_ = true;
    if (static_cast<int>(buffer_u_.size()) < options_.baseline_samples) return FeedStatus::used;
    // The baseline is known: subtract it from the buffered samples too and rotate them in,
    // so that the factor is that of the whole record (fit_fir with offset = baseline).
    const double K = static_cast<double>(buffer_u_.size());
    double su = 0.0, sy = 0.0;
    for (std::size_t i = 0; i < buffer_u_.size(); ++i) su += buffer_u_[i], sy += buffer_y_[i];
    baseline_u_ = su / K;
    baseline_y_ = sy / K;
    const double before = options_.prewindow == Prewindow::hold ? buffer_u_.front() - baseline_u_ : 0.0;
    reg_.head(n_).setConstant(before);
    reg_.tail(nm_).setConstant(std::abs(before) > kBaselineLevelTolerance ? 1.0 : 0.0);
    state_ = LiveState::warming_up;
    for (std::size_t i = 0; i < buffer_u_.size(); ++i) absorb(buffer_u_[i] - baseline_u_, buffer_y_[i] - baseline_y_);
    buffer_u_ = {};
    buffer_y_ = {};
  } else {
    if (!u_ok) {
      if (!have_u_) {
        ++counters_.samples_refused;
        return FeedStatus::refused;
      }
      u = last_u_;  // input channels hold until the next value (DESIGN.md, session CSV)
      ++counters_.inputs_held;
      status = FeedStatus::input_held;
    }
    if (!have_u_) {
      // Constant mode's first input: the prewindow (fit_fir's on the raw record).
      reg_.setConstant(options_.prewindow == Prewindow::hold ? u : 0.0);
      have_u_ = true;
    }
    last_u_ = u;
    if (!y_ok) {
      ++counters_.outputs_missing;
      status = FeedStatus::output_missing;
    }
    absorb(u - baseline_u_, y_ok ? y - baseline_y_ : kNaN);
    if (state_ == LiveState::tracking) {
      cached_.reset();
      if (nm_ > 0 && counters_.samples_used >= next_offset_search_at_)
        search_offset(delta_ - options_.input_offset_step, delta_ + options_.input_offset_step, 0);
      if (options_.tune.tuning == Tuning::fixed || !options_.retune) {
        hyper_.sigma2 = sigma2_now(qr_data());
      } else {
        step();
      }
      return status;
    }
  }

  // Warming up: tune once enough samples are in and the least-squares noise variance exists.
  if (state_ == LiveState::warming_up && counters_.samples_used >= next_tune_at_ &&
      n_eff_ - p0_ > static_cast<double>(n_) + 1.0)
    start_tracking();
  return status;
}

void LiveFir::absorb(double u, double y) {
  const int m = m_;
  const bool has_row = std::isfinite(y);
  if (has_row) {
    if (p0_ > 0) row_(0) = 1.0;
    row_.segment(p0_, n_ + nm_) = reg_;
    row_(m - 1) = y;
  }
  // Sliding window: the slot of this sample time takes the new row; the row it held (the
  // sample time W samples ago) leaves once the new one is in.
  bool leaving = false;
  if (window_slots_ > 0) {
    const auto slot = static_cast<std::size_t>(ring_head_);
    leaving = ring_filled_ == window_slots_ && ring_has_row_[slot];
    double* ring_row = ring_.data() + static_cast<std::ptrdiff_t>(ring_head_) * m;
    if (leaving) std::copy(ring_row, ring_row + m, work_.data());
    if (has_row) std::copy(row_.data(), row_.data() + m, ring_row);
    ring_has_row_[slot] = has_row ? 1 : 0;
    ring_head_ = (ring_head_ + 1) % window_slots_;
    ring_filled_ = std::min(ring_filled_ + 1, window_slots_);
  }
  if (has_row) {
    rotate_in(row_.data());
    n_eff_ = f_ * n_eff_ + 1.0;
    sum_y_ = f_ * sum_y_ + y;
    sum_yy_ = f_ * sum_yy_ + y * y;
    ++counters_.samples_used;
  } else {
    // A missing output: the row is absent (weight 0) but the others still age.
    R_ *= sqrt_f_;
    n_eff_ *= f_;
    sum_y_ *= f_;
    sum_yy_ *= f_;
  }
  if (window_slots_ > 0) {
    if (leaving) {
      const double y_old = work_(m - 1);
      ++counters_.rows_removed;
      if (downdate(work_.data())) {
        n_eff_ -= 1.0;
        sum_y_ -= y_old;
        sum_yy_ -= y_old * y_old;
      } else {
        rebuild();
      }
    }
    if (++since_rebuild_ >= window_slots_) rebuild();
  }
  // Shift register: phi_{t+1} = [u(t), u(t-1), ..., u(t-n+1)] (and the indicators' the same).
  std::copy_backward(reg_.data(), reg_.data() + n_ - 1, reg_.data() + n_);
  reg_(0) = u;
  if (nm_ > 0) {
    std::copy_backward(reg_.data() + n_, reg_.data() + n_ + nm_ - 1, reg_.data() + n_ + nm_);
    reg_(n_) = std::abs(u) > kBaselineLevelTolerance ? 1.0 : 0.0;
  }
}

void LiveFir::rotate_in(double* x) {
  const int m = m_;
  double* R = R_.data();  // row-major: row i starts at R + i * m
  // Forget (scale by sqrt f) and rotate [1, phi_t, y_t] into the factor, row by row:
  // the rotation in the (i, new) plane zeroes x_i against R_ii (kept >= 0).
  for (int i = 0; i < m; ++i) {
    double* Ri = R + static_cast<std::ptrdiff_t>(i) * m;
    const double a = Ri[i] * sqrt_f_, b = x[i];
    if (b == 0.0) {
      for (int j = i; j < m; ++j) Ri[j] *= sqrt_f_;
      continue;
    }
    const double r = std::hypot(a, b), c = a / r, s = b / r;
    for (int j = i; j < m; ++j) {
      const double rj = Ri[j] * sqrt_f_, xj = x[j];
      Ri[j] = c * rj + s * xj;
      x[j] = c * xj - s * rj;
    }
    Ri[i] = r;
  }
}

bool LiveFir::downdate(const double* x) {
  const int m = m_;
  double* R = R_.data();
  const auto at = [&](int i, int j) -> double& { return R[static_cast<std::ptrdiff_t>(i) * m + j]; };
  // R^T a = x by forward substitution (R^T is lower triangular).
  std::vector<double> a(static_cast<std::size_t>(m)), c(a.size()), s(a.size());
  double norm2 = 0.0;
  for (int i = 0; i < m; ++i) {
    double v = x[i];
    for (int k = 0; k < i; ++k) v -= at(k, i) * a[static_cast<std::size_t>(k)];
    if (!(at(i, i) > 0.0)) return false;  // a singular factor: nothing to solve against
    a[static_cast<std::size_t>(i)] = v / at(i, i);
    norm2 += a[static_cast<std::size_t>(i)] * a[static_cast<std::size_t>(i)];
  }
  if (!(norm2 < 1.0 - kDowndateMargin)) return false;
  // The rotations that take [a; alpha] to [0; 1], last component first.
  double alpha = std::sqrt(1.0 - norm2);
  for (int i = m - 1; i >= 0; --i) {
    const double ai = a[static_cast<std::size_t>(i)], r = std::hypot(alpha, ai);
    c[static_cast<std::size_t>(i)] = alpha / r;
    s[static_cast<std::size_t>(i)] = ai / r;
    alpha = r;
  }
  // Applied to [R; 0] row by row from the last: column j meets rotations j, j-1, ..., 0 in
  // that order (dchdd's column loop, reordered to run along R's rows); z ends as x.
  std::fill(a.begin(), a.end(), 0.0);  // z
  for (int i = m - 1; i >= 0; --i) {
    const double ci = c[static_cast<std::size_t>(i)], si = s[static_cast<std::size_t>(i)];
    double* Ri = R + static_cast<std::ptrdiff_t>(i) * m;
    for (int j = i; j < m; ++j) {
      double& zj = a[static_cast<std::size_t>(j)];
      const double t = ci * zj + si * Ri[j];
      Ri[j] = ci * Ri[j] - si * zj;
      zj = t;
    }
    if (Ri[i] < 0.0)  // rows are free in sign (R^T R is unchanged); keep R_ii >= 0 as rotate_in does
      for (int j = i; j < m; ++j) Ri[j] = -Ri[j];
  }
  return true;
}

void LiveFir::rebuild() {
  const int m = m_;
  R_.setZero();
  n_eff_ = sum_y_ = sum_yy_ = 0.0;
  const long first = ring_filled_ == window_slots_ ? ring_head_ : 0;
  Eigen::VectorXd x(m);
  for (long k = 0; k < ring_filled_; ++k) {
    const long slot = (first + k) % window_slots_;
    if (!ring_has_row_[static_cast<std::size_t>(slot)]) continue;
    const double* ring_row = ring_.data() + static_cast<std::ptrdiff_t>(slot) * m;
    std::copy(ring_row, ring_row + m, x.data());
    const double y = x(m - 1);
    rotate_in(x.data());
    n_eff_ += 1.0;
    sum_y_ += y;
    sum_yy_ += y * y;
  }
  since_rebuild_ = 0;
  ++counters_.factor_rebuilds;
}

QrData LiveFir::qr_data() const { return problem(delta_); }

QrData LiveFir::problem(double delta) const {
  const int m = m_;
  QrData d;
  if (nm_ > 0) {
    // [Phi_u - delta Phi_m, Y] = Q' [R_u - delta R_m, r_y]: one Householder QR of that
    // m x (n + 1) block gives the problem of the map delta (header, Input map).
    Eigen::MatrixXd B(m, n_ + 1);
    B.leftCols(n_) = R_.leftCols(n_) - delta * R_.middleCols(n_, nm_);
    B.col(n_) = R_.col(m - 1);
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(B);
    const Eigen::MatrixXd T = qr.matrixQR().topRows(n_ + 1).triangularView<Eigen::Upper>();
    d.R1 = T.topLeftCorner(n_, n_);
    d.r2 = T.col(n_).head(n_);
    d.r3 = std::abs(T(n_, n_));
    d.n_samples = n_eff_;
    return d;
  }
  // Constant mode: the trailing block, i.e. the factor with the constant projected out
  // (header, Offsets), one effective sample fewer, as fit_fir's constant mode.
  d.R1 = R_.block(p0_, p0_, n_, n_);
  d.r2 = R_.col(m - 1).segment(p0_, n_);
  d.r3 = std::abs(R_(m - 1, m - 1));
  d.n_samples = n_eff_ - p0_;
  return d;
}

double LiveFir::sigma2_now(const QrData& d) const {
  if (options_.sigma2) return *options_.sigma2;
  if (options_.tune.tuning == Tuning::ml && options_.tune.noise == NoiseMode::joint) return hyper_.sigma2;
  const int m = m_;
  const double dof = n_eff_ - p0_ - static_cast<double>(n_);
  const double r3 = d.r3;
  double s2 = dof > 0 ? r3 * r3 / dof : kNaN;
  if (!(s2 > 0) || !std::isfinite(s2)) {
    // An exact least-squares fit (noise-free data): as fit_fir, a tiny fraction of the
    // output energy.
    // Constant mode: the energy about the weighted mean (the projected block's last column).
    const double energy = p0_ > 0 ? R_.col(m - 1).segment(1, n_ + 1).squaredNorm() : sum_yy_;
    s2 = std::max(1e-12 * energy / std::max(n_eff_, 1.0), 1e-300);
  }
  return s2;
}

// The profile of the marginal likelihood in delta at the current kernel hyperparameters
// (the noise variance as the mode gives it at each delta): grid > 0 points over [lo, hi]
// first (the whole range, once), then a golden-section search of the best bracket to
// 1e-3 input units (a 0.1 % change of the step's unit; the gain moves by about its
// fraction of the rest-to-exercise step). Ends with the factor of the best delta in use.
void LiveFir::search_offset(double lo, double hi, int grid) {
  constexpr double kTolerance = 1e-3;
  lo = std::max(lo, options_.input_offset_min);
  hi = std::min(hi, options_.input_offset_max);
  const auto cost = [&](double delta) {
    const QrData d = problem(delta);
    ++counters_.evaluations;
    return evaluate(d, options_.kernel, hyper_.kernel, sigma2_now(d)).neg2_log_marglik;
  };
  if (grid > 1) {
    const double h = (hi - lo) / (grid - 1);
    double best = HUGE_VAL, at = delta_;
    for (int i = 0; i < grid; ++i) {
      const double x = lo + h * i, c = cost(x);
      if (c < best) best = c, at = x;
    }
    lo = std::max(lo, at - h);
    hi = std::min(hi, at + h);
  }
  constexpr double kGolden = 0.6180339887498949;
  double a = lo, b = hi, x1 = b - kGolden * (b - a), x2 = a + kGolden * (b - a);
  double c1 = cost(x1), c2 = cost(x2);
  while (b - a > kTolerance) {
    if (!(c2 < c1)) {  // a NaN cost (a failed factor) counts as the worse side
      b = x2, x2 = x1, c2 = c1;
      x1 = b - kGolden * (b - a);
      c1 = cost(x1);
    } else {
      a = x1, x1 = x2, c1 = c2;
      x2 = a + kGolden * (b - a);
      c2 = cost(x2);
    }
  }
  const double best = c1 < c2 ? x1 : x2;
  if (std::isfinite(std::min(c1, c2))) delta_ = best;
  cached_.reset();
  ++counters_.offset_searches;
  next_offset_search_at_ = counters_.samples_used + options_.input_offset_period;
  // A local search that ends on an edge of its bracket inside the range has not found the
  // minimum (the data moved it further, or the start was on a flat profile, e.g. the rest
  // alone): the whole range again, with the grid.
  const bool on_edge = (best - lo < 2.0 * kTolerance && lo > options_.input_offset_min) ||
                       (hi - best < 2.0 * kTolerance && hi < options_.input_offset_max);
  if (grid == 0 && on_edge) search_offset(options_.input_offset_min, options_.input_offset_max, kWholeRange);
}

void LiveFir::start_tracking() {
  // The map first, at the starting hyperparameters, over its whole range (header, Input
  // map); again around it once the batch tune has moved them.
  if (nm_ > 0) search_offset(options_.input_offset_min, options_.input_offset_max, kWholeRange);
  const QrData d = qr_data();
  const double s2 = sigma2_now(d);
  const KernelKind kind = options_.kernel;
  if (options_.tune.tuning == Tuning::fixed) {
    hyper_ = Hyper{options_.kernel_params, s2};
    message_ = "fixed hyperparameters";
    state_ = LiveState::tracking;
    return;
  }
  const TuneResult t = tune(d, kind, Hyper{options_.kernel_params, s2}, options_.tune);
  counters_.evaluations += t.evaluations;
  if (!std::isfinite(t.criterion)) {
    // Try again after another n samples rather than on every sample (each try costs tens
    // of O(n^3) evaluations).
    message_ = "batch tune failed (" + t.message + "); retrying after " + std::to_string(n_) + " more samples";
    next_tune_at_ = counters_.samples_used + n_;
    return;
  }
  message_ = "batch tune at " + std::to_string(counters_.samples_used) + " samples: " + t.message;
  hyper_ = t.hyper;
  if (nm_ == 0) return start_tracking_steps(d);
  search_offset(delta_ - options_.input_offset_step, delta_ + options_.input_offset_step, 0);
  start_tracking_steps(qr_data());
}

void LiveFir::start_tracking_steps(const QrData& d) {
  const KernelKind kind = options_.kernel;
  const NoiseMode noise = options_.tune.noise;
  const double s2 = sigma2_now(d);
  z_ = to_z(kind, noise, hyper_);
  state_ = LiveState::tracking;
  if (!options_.retune) return;

  // The starting inverse Hessian: the inverse of a forward-difference Hessian of the
  // analytic gradient at the batch optimum (p + 1 gradient evaluations, once). Its
  // eigenvalues are made positive (|.| with a floor) so that -H g is a descent direction.
  const Eigen::Index p = z_.size();
  const CostGradient g0 = ml_cost_gradient(d, kind, noise, z_, s2);
  ++counters_.evaluations;
  Eigen::MatrixXd Hess(p, p);
  bool ok = std::isfinite(g0.cost) && g0.grad.allFinite();
  constexpr double kH = 1e-4;
  for (Eigen::Index j = 0; j < p && ok; ++j) {
    Eigen::VectorXd zj = z_;
    double h = kH;
    zj(j) += h;
    CostGradient gj = ml_cost_gradient(d, kind, noise, zj, s2);
    ++counters_.evaluations;
    if (!std::isfinite(gj.cost)) {  // at the domain's edge: step the other way
      h = -kH;
      zj(j) = z_(j) + h;
      gj = ml_cost_gradient(d, kind, noise, zj, s2);
      ++counters_.evaluations;
    }
    ok = std::isfinite(gj.cost) && gj.grad.allFinite();
    if (ok) Hess.col(j) = (gj.grad - g0.grad) / h;
  }
  if (ok) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Hess + Hess.transpose()));
    const Eigen::VectorXd ev = es.eigenvalues().cwiseAbs();
    const double top = ev.maxCoeff();
    ok = std::isfinite(top) && top > 0;
    if (ok) {
      const Eigen::VectorXd inv = ev.cwiseMax(1e-8 * top).cwiseInverse();
      H_ = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    }
  }
  if (!ok) H_ = Eigen::MatrixXd::Identity(p, p) * 1e-3;
  radius_ = options_.max_step_z;
  if (ok) {
    g_ = g0.grad;
    propose(g_);
  } else {
    s_.resize(0);
  }
}

// BFGS update of the inverse Hessian (Nocedal and Wright, eq. 6.17), skipped unless the
// curvature condition s^T y > 0 holds (which keeps H positive definite).
void LiveFir::bfgs_update(const Eigen::VectorXd& s, const Eigen::VectorXd& y) {
  const double sy = s.dot(y);
  if (!(sy > 1e-12 * s.norm() * y.norm()) || !std::isfinite(sy)) return;
  const double rho = 1.0 / sy;
  const Eigen::Index p = s.size();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(p, p);
  H_ = (I - rho * s * y.transpose()) * H_ * (I - rho * y * s.transpose()) + rho * s * s.transpose();
}

void LiveFir::step() {
  const QrData d = qr_data();
  const KernelKind kind = options_.kernel;
  const NoiseMode noise = options_.tune.noise;
  const double s2 = sigma2_now(d);
  last_step_accepted_ = false;
  const bool pending = s_.size() > 0;
  const Eigen::VectorXd at = pending ? Eigen::VectorXd(z_ + s_) : z_;
  const CostGradient cg = ml_cost_gradient(d, kind, noise, at, s2);
  ++counters_.evaluations;
  const bool finite = std::isfinite(cg.cost) && cg.grad.allFinite() && cg.theta.allFinite();
  if (!pending) {  // no step to judge (the last evaluation failed): start again from z
    if (!finite) return;
    if (noise != NoiseMode::joint) hyper_.sigma2 = s2;
    g_ = cg.grad;
    cached_ = Evaluation{cg.factor, 0.0, cg.cost, cg.rss, 0.0, cg.theta, {}};
    propose(g_);
    return;
  }
  ++counters_.steps;
  if (!finite) {  // outside what can be evaluated: refuse, and retry from z next sample
    radius_ *= 0.5;
    s_.resize(0);
    return;
  }
  bfgs_update(s_, cg.grad - g_);
  if (0.5 * (g_ + cg.grad).dot(s_) <= 0.0) {
    z_ = at;
    g_ = cg.grad;
    hyper_ = from_z(kind, noise, z_, s2);
    cached_ = Evaluation{cg.factor, 0.0, cg.cost, cg.rss, 0.0, cg.theta, {}};
    radius_ = std::min(options_.max_step_z, 2.0 * radius_);
    last_step_accepted_ = true;
    ++counters_.steps_accepted;
  } else {
    radius_ *= 0.5;
    if (noise != NoiseMode::joint) hyper_.sigma2 = s2;
  }
  propose(g_);
}

// The next step from z_: quasi-Newton direction -H g, inside the trust radius and the domain.
void LiveFir::propose(const Eigen::VectorXd& g) {
  Eigen::VectorXd dir = -H_ * g;
  if (!(dir.dot(g) < 0)) {
    // Not a descent direction (H lost positive definiteness to rounding): steepest descent.
    H_ = Eigen::MatrixXd::Identity(g.size(), g.size()) * (options_.max_step_z / std::max(g.norm(), 1e-300));
    dir = -H_ * g;
  }
  if (const double len = dir.norm(); len > radius_) dir *= radius_ / len;
  s_ = project_into_domain(options_.kernel, options_.tune.noise, z_ + dir) - z_;
}

LiveEstimate LiveFir::snapshot(bool with_sd) const {
  LiveEstimate out;
  out.n_samples = n_eff_;
  if (state_ == LiveState::collecting_baseline) {
    out.message = "collecting the baseline (" + std::to_string(buffer_u_.size()) + " of " +
                  std::to_string(options_.baseline_samples) + " samples)";
    return out;
  }
  if (state_ == LiveState::warming_up) {
    out.message = "warming up (" + std::to_string(counters_.samples_used) + " of " + std::to_string(next_tune_at_) +
                  " samples)";
    if (!message_.empty()) out.message += "; " + message_;
    return out;
  }
  Evaluation e;
  if (cached_ && !with_sd) {
    e = *cached_;
  } else {
    e = evaluate(qr_data(), options_.kernel, hyper_.kernel, hyper_.sigma2, {.dof = with_sd, .posterior_sd = with_sd});
  }
  out.message = message_;
  if (!e.theta.allFinite() || !std::isfinite(e.neg2_log_marglik)) {
    out.message = "the estimate is not finite (numerical failure)";
    return out;
  }
  out.available = true;
  out.hyper = hyper_;
  out.theta = e.theta;
  out.theta_sd = e.theta_sd;
  out.step_response.resize(n_);
  double acc = 0.0;
  for (int k = 0; k < n_; ++k) out.step_response(k) = acc += e.theta(k);
  out.gain = acc;
  const int m = m_;
  double spread = 0.0;
  if (p0_ > 0) {
    // The first row of the factor: rho0 c0 + rho1^T theta = rhoy (|W^1/2 (Y - 1 c0 - Phi theta)|^2
    // is minimised over the unregularised c0 given theta), rho0 = sqrt(sum of weights) > 0.
    out.intercept = (R_(0, m - 1) - R_.row(0).segment(1, n_).dot(e.theta)) / R_(0, 0);
    // |y - weighted mean y|^2 from the projected block: |r2|^2 + r3^2 (no cancellation).
    spread = R_.col(m - 1).segment(1, n_ + 1).squaredNorm();
  } else {
    spread = sum_yy_ - (n_eff_ > 0 ? sum_y_ * sum_y_ / n_eff_ : 0.0);
  }
  out.neg2_log_marglik = e.neg2_log_marglik;
  out.rss = e.rss;
  out.fit = spread > 0 ? 1.0 - std::sqrt(std::max(e.rss, 0.0) / spread) : kNaN;
  out.dof = e.dof;
  out.factor = e.factor;
  return out;
}

FirModel LiveFir::fir_model(bool with_sd) const {
  const LiveEstimate e = snapshot(with_sd);
  FirModel m;
  if (!e.available) {
    m.status = FitStatus::failed;
    m.message = e.message;
    return m;
  }
  m.status = e.factor == FactorStatus::cholesky ? FitStatus::ok : FitStatus::warning;
  m.message = "live: " + std::string(to_string(options_.window)) + " W = " + number(options_.window_samples) +
              " samples, effective N = " + number(n_eff_) + "; " +
              e.message;
  if (e.factor != FactorStatus::cholesky) m.message += "; Q factored by " + std::string(to_string(e.factor));
  m.kernel = options_.kernel;
  m.tuning = options_.tune.tuning;
  m.noise = options_.tune.noise;
  m.sigma2_fixed_by_user = options_.sigma2.has_value();
  m.hyper = e.hyper;
  m.order = n_;
  m.sample_time_s = options_.sample_time_s;
  m.offset = options_.offset;
  m.prewindow = options_.prewindow;
  // As fit_fir: baseline mode records K and the baseline; constant mode the constant term
  // on the raw input (predict() then adds it to Phi(u) theta).
  m.baseline_samples = p0_ > 0 ? 0 : options_.baseline_samples;
  m.baseline_input = baseline_u_;
  m.input_offset = delta_;
  m.baseline_output = p0_ > 0 ? e.intercept : baseline_y_;
  m.impulse_response = e.theta;
  m.impulse_response_sd = e.theta_sd;
  m.step_response = e.step_response;
  m.gain = e.gain;
  m.time_index_s = time_index(e.step_response, options_.sample_time_s);
  m.fit = e.fit;
  m.noise_variance = e.hyper.sigma2;
  m.neg2_log_marglik = e.neg2_log_marglik;
  m.dof = e.dof;
  m.criterion = e.neg2_log_marglik;
  m.n_samples = static_cast<int>(std::lround(n_eff_));
  m.evaluations = static_cast<int>(std::min<long>(counters_.evaluations, std::numeric_limits<int>::max()));
  m.factor = e.factor;
  return m;
}

}  // namespace physiod::identification
