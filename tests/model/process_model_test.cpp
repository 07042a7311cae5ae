// Fixed-order process models with delay (model/identification/process_model.h): known
// systems are recovered from their own simulated output plus noise; documented seeds.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "model/identification/process_model.h"

namespace physiod::identification {
namespace {

// Stair-like phase levels 0/1/2 held 40 to 120 s after a 150-s rest; seed given.
Eigen::VectorXd phase_input(int N, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> level(0, 2), hold(40, 120);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(N);
  for (int t = 150; t < N;) {
    const int v = level(rng), len = hold(rng);
    for (int k = 0; k < len && t < N; ++k) u(t++) = v;
  }
  return u;
}

struct Truth {
  int order;
  double gain, delay_s;
  std::array<double, 3> t_s;
};

ProcessModel truth_model(const Truth& t) {
  ProcessModel m;
  m.order = t.order;
  m.gain = t.gain;
  m.delay_s = t.delay_s;
  m.time_constants_s = t.t_s;
  return m;
}

TEST(ProcessModel, RecoversKnownFirstSecondAndThirdOrderSystems) {
  const Truth systems[] = {
      {1, 600.0, 12.0, {25.0, 0, 0}},
      {2, 500.0, 6.0, {40.0, 8.0, 0}},
      {3, 450.0, 4.0, {35.0, 10.0, 3.0}},
  };
  for (const Truth& t : systems) {
    const int N = 1500;
    const Eigen::VectorXd u = phase_input(N, 100 + t.order);
    const Eigen::VectorXd clean = simulate(truth_model(t), u);
    std::mt19937 rng(200 + t.order);
    std::normal_distribution<double> e(0.0, 30.0);  // ml/min, about 6 % of the swing
    Eigen::VectorXd y = clean;
    for (int k = 0; k < N; ++k) y(k) += e(rng);
    ProcessModelOptions o;
    o.order = t.order;
    o.time_index_s = 40.0;  // a rough start, as from an FIR Time Index
    const ProcessModel m = fit_process_model(u, y, o);
    std::printf("[ measured ] order %d: K %.2f (true %.0f), T %.2f %.2f %.2f (true %.0f %.0f %.0f), L %.2f (true %.0f), "
                "fit %.4f, %d iterations, %d simulations, %s\n",
                t.order, m.gain, t.gain, m.time_constants_s[0], m.time_constants_s[1], m.time_constants_s[2], t.t_s[0],
                t.t_s[1], t.t_s[2], m.delay_s, t.delay_s, m.fit, m.iterations, m.evaluations, to_string(m.status).c_str());
    EXPECT_EQ(m.status, ProcessStatus::ok) << m.message;
    EXPECT_NEAR(m.gain, t.gain, 0.02 * t.gain);
    EXPECT_NEAR(m.time_constants_s[0], t.t_s[0], 0.1 * t.t_s[0]);
    // The response's overall lag (delay plus the sum of the time constants) is what the
    // data pin down; how it splits between L and the small poles is less well determined.
    const double lag = m.delay_s + m.time_constants_s[0] + m.time_constants_s[1] + m.time_constants_s[2];
    const double true_lag = t.delay_s + t.t_s[0] + t.t_s[1] + t.t_s[2];
    EXPECT_NEAR(lag, true_lag, 0.05 * true_lag);
    if (t.order == 1) {
      EXPECT_NEAR(m.delay_s, t.delay_s, 1.5);
    }
    EXPECT_LT((simulate(m, u) - clean).norm() / clean.norm(), 0.02);
  }
}

TEST(ProcessModel, BadInputIsAStatus) {
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(100, 0, 1), y = Eigen::VectorXd::Zero(100);
  EXPECT_EQ(fit_process_model(u, y, {.order = 4}).status, ProcessStatus::failed);
  EXPECT_EQ(fit_process_model(Eigen::VectorXd::Ones(100), y, {}).message, "constant input: nothing to identify");
  Eigen::VectorXd bad = u;
  bad(3) = std::nan("");
  EXPECT_EQ(fit_process_model(bad, y, {}).status, ProcessStatus::failed);
  EXPECT_EQ(fit_process_model(u.head(10), y.head(10), {}).status, ProcessStatus::failed);
}

}  // namespace
}  // namespace physiod::identification
