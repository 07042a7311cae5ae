// Fixed-order process models with delay, output-error fit (see process_model.h).
#include "model/identification/process_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "model/identification/fir.h"

namespace physiod::identification {

std::string to_string(ProcessStatus s) {
  switch (s) {
    case ProcessStatus::ok: return "ok";
    case ProcessStatus::not_converged: return "not_converged";
    case ProcessStatus::failed: return "failed";
  }
  return "?";
}

namespace {

constexpr double kTMin = 0.1, kTMax = 3000.0;

struct Params {
  double gain, delay_s;
  std::array<double, 3> t_s;
};

// p = [K, log T_1 .. log T_order, L]
Params unpack(const Eigen::VectorXd& p, int order) {
  Params q{p(0), p(order + 1), {0, 0, 0}};
  for (int i = 0; i < order; ++i) q.t_s[static_cast<std::size_t>(i)] = std::exp(p(1 + i));
  return q;
}

Eigen::VectorXd clamp_to_bounds(Eigen::VectorXd p, int order, double max_delay) {
  for (int i = 0; i < order; ++i) p(1 + i) = std::clamp(p(1 + i), std::log(kTMin), std::log(kTMax));
  p(order + 1) = std::clamp(p(order + 1), 0.0, max_delay);
  return p;
}

Eigen::VectorXd simulate_params(const Params& q, int order, double ts, const Eigen::VectorXd& u) {
  const Eigen::Index N = u.size();
  Eigen::VectorXd v(N), y(N);
  const double shift = q.delay_s / ts;  // samples
  for (Eigen::Index k = 0; k < N; ++k) {
    const double at = static_cast<double>(k) - shift;
    if (at <= 0) {
      v(k) = u(0);
      continue;
    }
    const auto i0 = static_cast<Eigen::Index>(std::floor(at));
    const double frac = at - static_cast<double>(i0);
    v(k) = i0 + 1 < N ? (1.0 - frac) * u(i0) + frac * u(i0 + 1) : u(N - 1);
  }
  // Sections in cascade, each started at its steady state for the first input (held
  // before the record, as the FIR's prewindow). The first is strictly proper (its output
  // at k sees inputs up to k - 1); the later ones filter the current sample of the one
  // before, so that the cascade adds no extra whole-sample delays.
  Eigen::VectorXd x = v;
  for (int s = 0; s < order; ++s) {
    const double a = std::exp(-ts / q.t_s[static_cast<std::size_t>(s)]);
    double state = x(0);
    for (Eigen::Index k = 0; k < N; ++k) {
      const double in = x(k);
      if (s == 0) {
        x(k) = state;
        state = a * state + (1.0 - a) * in;
      } else {
        state = a * state + (1.0 - a) * in;
        x(k) = state;
      }
    }
  }
  y = q.gain * x;
  return y;
}

struct Start {
  Eigen::VectorXd p;
};

}  // namespace

Eigen::VectorXd simulate(const ProcessModel& m, const Eigen::VectorXd& u) {
  const Params q{m.gain, m.delay_s, m.time_constants_s};
  return simulate_params(q, m.order, m.sample_time_s, u);
}

// The minimiser is a projected LM of its own rather than kinetics/levenberg_marquardt.h:
// that one has no bounds, and here they matter (on real VO2 records the second- and
// third-order fits put the delay on its bound 0 and the smallest pole on 0.1 s; without
// holding such parameters on the bound the iteration crawls along it).
ProcessModel fit_process_model(const Eigen::VectorXd& u, const Eigen::VectorXd& y, const ProcessModelOptions& o) {
  ProcessModel best;
  best.order = o.order;
  best.sample_time_s = o.sample_time_s;
  if (o.order < 1 || o.order > 3) {
    best.message = "order must be 1, 2 or 3";
    return best;
  }
  if (u.size() != y.size() || u.size() < 20) {
    best.message = "need input and output of the same length, at least 20 samples";
    return best;
  }
  if (!u.allFinite() || !y.allFinite()) {
    best.message = "input or output holds NaN or infinity";
    return best;
  }
  if (u.maxCoeff() == u.minCoeff()) {
    best.message = "constant input: nothing to identify";
    return best;
  }
  const int n_p = o.order + 2;
  const double ts = o.sample_time_s;
  const double max_delay = std::max(0.0, o.max_delay_s);

  // Starts: gain from the option or a least-squares fit of a first-order guess; the
  // dominant time constant from the Time Index (a first-order step reaches 75 % at
  // L + T ln 4), split over the poles; delays 0 and a quarter of the Time Index.
  const double ti = o.time_index_s > 0 ? o.time_index_s : 30.0;
  double k0 = o.gain;
  if (!(std::abs(k0) > 0)) {
    const Params guess{1.0, 0.0, {ti / std::log(4.0), 0, 0}};
    const Eigen::VectorXd s = simulate_params(guess, 1, ts, u);
    k0 = s.squaredNorm() > 0 ? s.dot(y) / s.squaredNorm() : 1.0;
  }
  std::vector<Start> starts;
  for (double delay : {0.0, std::min(max_delay, 0.25 * ti)}) {
    for (double share : {1.0, 0.6}) {
      const double t_dom = std::max(1.0, share * (ti - delay) / std::log(4.0));
      Eigen::VectorXd p(n_p);
      p(0) = k0;
      const double split[3][3] = {{1.0, 0, 0}, {0.75, 0.25, 0}, {0.6, 0.25, 0.15}};
      for (int i = 0; i < o.order; ++i) p(1 + i) = std::log(std::max(kTMin, t_dom * split[o.order - 1][i]));
      p(o.order + 1) = delay;
      starts.push_back({clamp_to_bounds(p, o.order, max_delay)});
    }
  }

  double best_cost = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  auto residual = [&](const Eigen::VectorXd& p) {
    ++evaluations;
    return Eigen::VectorXd(y - simulate_params(unpack(p, o.order), o.order, ts, u));
  };
  for (const Start& s : starts) {
    Eigen::VectorXd p = s.p;
    Eigen::VectorXd r = residual(p);
    double cost = r.squaredNorm();
    double mu = 1e-3;
    bool converged = false;
    int it = 0;
    for (; it < o.max_iterations && !converged; ++it) {
      Eigen::MatrixXd J(y.size(), n_p);
      for (int j = 0; j < n_p; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(p(j)));
        Eigen::VectorXd pj = p;
        pj(j) += h;
        const Eigen::VectorXd pjc = clamp_to_bounds(pj, o.order, max_delay);
        const double hh = pjc(j) - p(j);
        if (hh == 0.0) {  // at an upper bound: step down instead
          pj(j) = p(j) - h;
          J.col(j) = (residual(clamp_to_bounds(pj, o.order, max_delay)) - r) / (-h);
        } else {
          J.col(j) = (residual(pjc) - r) / hh;
        }
      }
      Eigen::MatrixXd JtJ = J.transpose() * J;
      const Eigen::VectorXd g = J.transpose() * r;
      // Bounds: a parameter on its bound whose descent direction points out of the box is
      // held there for this step (projected LM); otherwise the clamp would eat every step
      // and the iteration crawl along the bound.
      const Eigen::VectorXd lo_b = clamp_to_bounds(Eigen::VectorXd::Constant(n_p, -1e300), o.order, max_delay);
      const Eigen::VectorXd hi_b = clamp_to_bounds(Eigen::VectorXd::Constant(n_p, 1e300), o.order, max_delay);
      Eigen::VectorXd g_free = g;
      for (int j = 1; j < n_p; ++j) {
        const bool at_lo = p(j) <= lo_b(j) && g(j) > 0, at_hi = p(j) >= hi_b(j) && g(j) < 0;
        if (!(at_lo || at_hi)) continue;
        JtJ.row(j).setZero();
        JtJ.col(j).setZero();
        JtJ(j, j) = 1.0;
        g_free(j) = 0.0;  // so its step is 0
      }
      bool improved = false;
      for (int tries = 0; tries < 12 && !improved; ++tries) {
        Eigen::MatrixXd A = JtJ;
        A.diagonal() += mu * JtJ.diagonal().cwiseMax(1e-12);
        const Eigen::VectorXd step = A.ldlt().solve(-g_free);
        if (!step.allFinite()) {
          mu *= 10.0;
          continue;
        }
        const Eigen::VectorXd p_new = clamp_to_bounds(p + step, o.order, max_delay);
        const Eigen::VectorXd r_new = residual(p_new);
        const double c_new = r_new.squaredNorm();
        if (c_new < cost) {
          // A relative decrease of 1e-8 is far below what the noise can tell apart.
          converged = (cost - c_new) <= 1e-8 * cost || (p_new - p).norm() <= 1e-9 * (1.0 + p.norm());
          p = p_new;
          r = r_new;
          cost = c_new;
          mu = std::max(mu / 10.0, 1e-12);
          improved = true;
        } else {
          mu *= 10.0;
        }
      }
      if (!improved) converged = true;  // no descent left at any damping: a (local) minimum
    }
    if (cost < best_cost) {
      best_cost = cost;
      const Params q = unpack(p, o.order);
      best.gain = q.gain;
      best.delay_s = q.delay_s;
      best.time_constants_s = q.t_s;
      std::sort(best.time_constants_s.begin(), best.time_constants_s.begin() + o.order, std::greater<>());
      best.iterations = it;
      best.status = converged ? ProcessStatus::ok : ProcessStatus::not_converged;
    }
  }
  best.evaluations = evaluations;
  best.rss = best_cost;
  best.fit = fit_ratio(simulate(best, u), y);
  if (best.status == ProcessStatus::not_converged)
    best.message = "stopped after " + std::to_string(o.max_iterations) + " iterations before converging";
  return best;
}

}  // namespace physiod::identification
