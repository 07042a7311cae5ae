// Re-fits of a stored session's models (daemon/records/model_refits.h) on a real SQLite
// file holding a stopped session: its grid from a known first-order response (gain 10,
// time constant 30 s, seed 7 noise of SD 0.3) and a whole-session model's options. The
// re-fit takes the kernel and order asked for and finds the gain; a running session is
// 409, none 404; the bound: a re-fit that cannot finish within it is 503 and keeps a
// second one out (429) until it has ended.
#include "daemon/records/model_refits.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <thread>

#include "db/session_store.h"
#include "model/signal/session_csv.h"
#include "tests/support/rng.h"
#include "tests/support/temp_dir.h"

namespace physiod::daemon::records {
namespace {

constexpr double kGain = 10.0, kTau_s = 30.0;

// A session CSV of the 1-s grid: rest 60 s, then phase steps (1 = up) of 90 s.
std::string grid_csv() {
  test::Rng rng(7);
  signal::Channel phase{"phase", {}}, vo2{"vo2_ml_min_kg", {}};
  double y = 0.0;
  for (int k = 0; k < 600; ++k) {
    const double u = k >= 60 && (k - 60) / 90 % 2 == 0 ? 1.0 : 0.0;
    y += (kGain * u - y) * (1.0 - std::exp(-1.0 / kTau_s));
    phase.series.t_s.push_back(k);
    phase.series.value.push_back(u);
    vo2.series.t_s.push_back(k);
    vo2.series.value.push_back(5.0 + y + 0.3 * rng.normal());
  }
  return signal::format_session_csv({phase, vo2}).text;
}

class ModelRefitsTest : public ::testing::Test {
 protected:
  ModelRefitsTest() {
    db::Database d = db::Database::open(path_);
    db::NewAthlete a;
    a.name = "Ann";
    db::NewSession s;
    s.athlete_id = db::create_athlete(d, a);
    s.started_utc = "2026-12-18T10:00:00Z";
    stopped_ = db::create_session(d, s);
    db::set_session_state(d, stopped_, db::SessionState::stopped, "2026-12-18T10:10:00Z");
    running_ = db::create_session(d, s);
    for (const std::int64_t id : {stopped_, running_}) {
      auto grid = d.prepare("INSERT INTO session_grids (session_id, seq, csv) VALUES (?, 1, ?)");
      grid.bind(1, id).bind(2, grid_csv()).run();
      auto model = d.prepare(
          "INSERT INTO models (session_id, seq, output, kind, json, options_json) VALUES (?, 2, 'vo2', 'whole_session', "
          "'{}', ?)");
      model.bind(1, id)
          .bind(2, R"({"input":"phase","output":"vo2_ml_min_kg","kernel":"ss","order":150,"baseline_samples":60,)"
                   R"("offset":"baseline","prewindow":"hold","tune":"ml","noise":"ls"})")
          .run();
    }
  }

  test::TempDir dir_;
  std::filesystem::path path_ = dir_.path() / "s.db";
  std::int64_t stopped_ = 0, running_ = 0;
};

TEST_F(ModelRefitsTest, TheKernelAndOrderAskedForOnTheStoredGrid) {
  const ModelRefits refits(path_, "physiod test");
  api::RefitRequest r;
  r.kernel = "tc";
  r.order = 120;
  const api::ExportReply reply = refits.refit(stopped_, r);
  ASSERT_EQ(reply.outcome, api::Outcome::ok) << reply.message;
  const nlohmann::json m = nlohmann::json::parse(reply.body);
  EXPECT_EQ(m["kernel"], "tc");
  EXPECT_EQ(m["order"], 120);
  EXPECT_EQ(m["output"], "vo2_ml_min_kg");
  EXPECT_EQ(m["software"], "physiod test");
  EXPECT_NEAR(m["gain"].get<double>(), kGain, 0.05 * kGain);
  EXPECT_EQ(reply.session_state, "stopped");
  // Left out: the stored kernel (ss), the order asked.
  r.kernel.reset();
  r.order = 100;
  const nlohmann::json ss = nlohmann::json::parse(refits.refit(stopped_, r).body);
  EXPECT_EQ(ss["kernel"], "ss");
  EXPECT_EQ(ss["order"], 100);
  r.kernel = "auto";
  EXPECT_EQ(refits.refit(stopped_, r).outcome, api::Outcome::ok);
  EXPECT_EQ(refits.refit(running_, r).outcome, api::Outcome::conflict);
  EXPECT_EQ(refits.refit(99, r).outcome, api::Outcome::not_found);
  r.output = api::ModelOutput::vco2;  // none stored
  EXPECT_EQ(refits.refit(stopped_, r).outcome, api::Outcome::not_found);
}

TEST_F(ModelRefitsTest, ARefitBeyondTheBoundIs503AndKeepsTheNextOutUntilItEnds) {
  const ModelRefits refits(path_, "physiod test", std::chrono::milliseconds(0));
  api::RefitRequest r;
  r.kernel = "auto";
  r.order = 200;
  EXPECT_THROW(refits.refit(stopped_, r), api::Unavailable);
  const api::ExportReply second = refits.refit(stopped_, r);
  EXPECT_EQ(second.outcome, api::Outcome::too_many_requests) << second.message;
  // The first goes on to its end, then the next one runs (and, bound 0, is 503 again).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool ran = false;
  while (!ran && std::chrono::steady_clock::now() < deadline) {
    try {
      ran = refits.refit(stopped_, r).outcome != api::Outcome::too_many_requests;
    } catch (const api::Unavailable&) {
      ran = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(ran);
  // The last one's fit ends before the file goes.
  while (refits.running()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

}  // namespace
}  // namespace physiod::daemon::records
