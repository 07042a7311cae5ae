// Calibration over REST (issue 15) on the real physiod --simulate, whose simulated IMU
// reads with known errors (--simulate-imu-errors: scale and symmetric cross-axis terms and
// offsets on the accelerometer, soft and hard iron on the magnetometer). The test starts
// the guided procedure (POST /api/v1/calibrations), follows its "calibration" frames on the
// watch and holds the simulated IMU in each target pose they name (PUT
// /api/v1/simulation/imu, the --simulate control), skipping one pose and taking it again
// later; it finishes, makes both stored calibrations active, and checks:
//   - G and o against the ideal calibration of the injected errors (G = D^-1, o = -D^-1 b,
//     model/calibration/pose_simulator.h): within 0.5 % per element of G, 0.05 m/s^2 and
//     0.5 uT per element of o. The bounds: a 2-s hold averages ~2250 accelerometer and ~200
//     magnetometer samples of the device model, whose noise and quantisation (4.8 mm/s^2,
//     0.15 uT) then move a pose's mean by well under 0.1 %; twelve poses fit 9 + 3
//     parameters per sensor, so a few tenths of a percent is the least a correct fit meets
//     and a wrong one (a transposed or inverted G, a sign error in o) is off by the errors
//     themselves, 3 % to 8 % and 0.2 m/s^2 to 30 uT;
//   - the IMU frames at rest: |a| several % off g before, within 0.5 % of g after; |m|
//     within 2 % of the field after;
//   - the next session takes the active calibrations;
//   - 409 for a session while the procedure runs and for a procedure during a session,
//     422 for a body without the field, an import of physio calibrate's JSON (201) and of
//     something else (422), and 404 for the simulation control without --simulate.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/raw_http.h"
#include "tests/support/sanitizers.h"
#include "tests/support/temp_dir.h"
#include "tests/support/watch_client.h"

namespace physiod::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using json = nlohmann::json;

// Session seconds per wall second: each pose's 2-s hold then takes 0.5 s of the test (1 s
// under the sanitizers, whose daemon is slower to take the samples).
constexpr double kSpeed = kSanitized ? 2.0 : 4.0;
constexpr double kG = 9.80665;   // the simulated athlete's gravity, m/s^2 (drivers/imu/motion.h)
constexpr double kField_uT = 50.0;  // and field (mid_latitude_field_uT), dipping 60 deg

// The injected errors: raw = D v + b.
const Eigen::Matrix3d kAccelD = (Eigen::Matrix3d() << 1.03, 0.012, -0.008,  //
                                 0.012, 0.97, 0.010,                         //
                                 -0.008, 0.010, 1.025)
                                    .finished();
const Eigen::Vector3d kAccelB{0.25, -0.18, 0.30};  // m/s^2
const Eigen::Matrix3d kMagD = (Eigen::Matrix3d() << 1.08, 0.04, 0.0,  //
                               0.04, 0.93, 0.03,                     //
                               0.0, 0.03, 1.02)
                                  .finished();
const Eigen::Vector3d kMagB{22.0, -15.0, 30.0};  // uT

json matrix_json(const Eigen::Matrix3d& m) {
  json j = json::array();
  for (int r = 0; r < 3; ++r) j.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return j;
}
json vector_json(const Eigen::Vector3d& v) { return {v(0), v(1), v(2)}; }
Eigen::Vector3d vector_of(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }
Eigen::Matrix3d matrix_of(const json& j) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) m.row(r) = vector_of(j[static_cast<std::size_t>(r)]).transpose();
  return m;
}

// Every watch class off but `on` (the hub sends them all by default).
std::string only(const std::string& on) {
  json m{{"class", "watch"}};
  for (const char* c : {"imu", "stride", "phase", "breath", "cue", "zone", "model", "session", "marker", "calibration",
                        "status"})
    m[c] = on == c;
  return m.dump();
}

// The mean |a| and |m| of the IMU frames over `duration`.
std::pair<double, double> imu_magnitudes(WatchClient& watch, std::chrono::milliseconds duration) {
  double a = 0.0, m = 0.0;
  int n = 0;
  for (const json& f : watch.read_for(duration)) {
    if (f["class"] != "imu") continue;
    a += vector_of(f["accel_mps2"]).norm();
    m += vector_of(f["mag_uT"]).norm();
    ++n;
  }
  if (n == 0) return {NAN, NAN};
  return {a / n, m / n};
}

TEST(PhysiodCalibration, TheGuidedProcedureOverRestRecoversTheInjectedErrorsAndCalibratesTheImu) {
  TempDir dir;
  const fs::path db = dir.path() / "s.db";
  write_file(dir.path() / "errors.json",
             json{{"accel", {{"D", matrix_json(kAccelD)}, {"b", vector_json(kAccelB)}}},
                  {"mag", {{"D", matrix_json(kMagD)}, {"b", vector_json(kMagB)}}}}
                 .dump());
  Process daemon({PHYSIOD_BIN, "--simulate", "--speed", std::to_string(kSpeed), "--simulate-imu-errors",
                  (dir.path() / "errors.json").string(), "--db", db.string(), "--listen", "127.0.0.1:0"});
  const std::string url = daemon_url(daemon);
  ASSERT_FALSE(url.empty()) << daemon.output();
  const TokenApi api(port_of(url), daemon_token(dir.path()));
  const auto streaming = [](const json& d) { return d.is_object() && d["state"] == "streaming"; };
  ASSERT_TRUE(streaming(wait_for_device(url, "imu", 20s, streaming))) << daemon.output();

  WatchClient watch(port_of(url));
  watch.send(only("imu"));
  // The sensor held flat and still: the injected errors show.
  ASSERT_EQ(api("PUT", "/api/v1/simulation/imu", R"({"up":[0,0,1]})").status, 200);
  watch.read_for(1500ms);  // the frames of before the pose (the watermark holds them 250 ms)
  const auto [a_before, m_before] = imu_magnitudes(watch, 1500ms);
  EXPECT_GT(std::abs(a_before / kG - 1.0), 0.02) << a_before;

  RawReply r = api("POST", "/api/v1/calibrations", R"({"hold_s":2})");
  EXPECT_EQ(r.status, 422) << r.body;  // no field: the magnetometer cannot be calibrated
  r = api("POST", "/api/v1/calibrations", R"({"field_uT":50,"inclination_deg":60})");
  ASSERT_EQ(r.status, 201) << r.body;
  json state = json::parse(r.body);
  EXPECT_EQ(state["poses"], 12);
  EXPECT_EQ(state["target"]["pose"], 1);
  EXPECT_EQ(api("POST", "/api/v1/calibrations", R"({"field_uT":50,"inclination_deg":60})").status, 409);
  r = api("POST", "/api/v1/sessions", R"({"athlete":{"name":"Ann","age_years":30}})");
  EXPECT_EQ(r.status, 409) << r.body;
  EXPECT_NE(r.body.find("calibration is running"), std::string::npos) << r.body;

  // Follow the frames: hold each target; skip pose 3 the first time. With every other pose
  // taken the procedure computes on 11 (done); pose 3 is then taken again, and it computes
  // anew on 12.
  watch.send(only("calibration"));
  int held = 0;
  bool skipped = false, retried = false;
  std::set<std::string> events;
  const auto deadline = std::chrono::steady_clock::now() + (kSanitized ? 240s : 120s);
  while (!(state["state"] == "done" && retried) && std::chrono::steady_clock::now() < deadline) {
    for (json& f : watch.read_for(100ms))
      if (f["class"] == "calibration") {
        if (f.contains("event")) events.insert(f["event"]["kind"].get<std::string>());
        state = std::move(f);
      }
    if (state["state"] == "done" && skipped && !retried) {
      EXPECT_EQ(state["accepted"], 11);
      EXPECT_EQ(state["skipped"], 1);
      r = api("POST", "/api/v1/calibrations/procedure/retry", R"({"pose":3})");
      ASSERT_EQ(r.status, 200) << r.body;
      state = json::parse(r.body);
      EXPECT_EQ(state["target"]["pose"], 3);
      retried = true;
    }
    if (!state.contains("target")) continue;
    const int pose = state["target"]["pose"];
    if (pose == 3 && !skipped) {
      ASSERT_EQ(api("POST", "/api/v1/calibrations/procedure/skip").status, 200);
      skipped = true;
      continue;
    }
    if (pose != held) {
      const json heading = state["target"]["heading_deg"];
      const json body{{"up", state["target"]["up"]}, {"heading_deg", heading.is_number() ? heading : json(0.0)}};
      ASSERT_EQ(api("PUT", "/api/v1/simulation/imu", body.dump()).status, 200);
      held = pose;
    }
  }
  ASSERT_EQ(state["state"], "done") << state.dump() << "\n" << daemon.output();
  EXPECT_TRUE(skipped && retried);
  for (const char* e : {"pose_accepted", "pose_skipped", "pose_retried"}) EXPECT_TRUE(events.count(e)) << e;
  EXPECT_EQ(state["accepted"], 12);
  EXPECT_GT(state["coverage"].get<double>(), 0.9);
  // A late joiner learns where the procedure stands at once (kept for the daemon).
  {
    WatchClient late(port_of(url));
    late.send(only("calibration"));
    bool seen = false;
    for (const json& f : late.read_for(1s)) seen = seen || (f["class"] == "calibration" && f["state"] == "done");
    EXPECT_TRUE(seen);
  }

  r = api("POST", "/api/v1/calibrations/procedure/finish");
  ASSERT_EQ(r.status, 200) << r.body;
  const json finished = json::parse(r.body);
  EXPECT_EQ(finished["state"], "stored");
  ASSERT_EQ(finished["stored"].size(), 2u) << finished.dump();
  EXPECT_TRUE(finished["accel"]["accepted"].get<bool>()) << finished.dump();
  EXPECT_TRUE(finished["mag"]["accepted"].get<bool>()) << finished.dump();
  EXPECT_EQ(finished["verdict"].get<std::string>().rfind("Calibration good", 0), 0u) << finished.dump();
  EXPECT_EQ(api("POST", "/api/v1/calibrations/procedure/finish").status, 409);  // it ended
  const int accel_id = finished["stored"][0], mag_id = finished["stored"][1];

  r = api("GET", "/api/v1/calibrations");
  ASSERT_EQ(r.status, 200);
  const json list = json::parse(r.body)["calibrations"];
  ASSERT_EQ(list.size(), 2u);
  for (const json& c : list) EXPECT_FALSE(c["active"].get<bool>()) << "stored is not active";

  // The estimates against the truth.
  const auto stored = [&](int id) {
    const RawReply got = api("GET", "/api/v1/calibrations/" + std::to_string(id));
    EXPECT_EQ(got.status, 200);
    return json::parse(got.body);
  };
  const json accel = stored(accel_id), mag = stored(mag_id);
  EXPECT_EQ(accel["sensor"], "accel");
  EXPECT_EQ(mag["sensor"], "mag");
  const Eigen::Matrix3d ga = matrix_of(accel["calibration"]["G"]), gm = matrix_of(mag["calibration"]["G"]);
  const Eigen::Vector3d oa = vector_of(accel["calibration"]["o"]), om = vector_of(mag["calibration"]["o"]);
  const Eigen::Matrix3d ga_true = kAccelD.inverse(), gm_true = kMagD.inverse();
  const Eigen::Vector3d oa_true = -ga_true * kAccelB, om_true = -gm_true * kMagB;
  const double g_error_a = (ga - ga_true).cwiseAbs().maxCoeff(), g_error_m = (gm - gm_true).cwiseAbs().maxCoeff();
  const double o_error_a = (oa - oa_true).cwiseAbs().maxCoeff(), o_error_m = (om - om_true).cwiseAbs().maxCoeff();
  std::printf("calibration over REST: |G - D^-1|max accel %.5f mag %.5f; |o - o_true|max accel %.4f m/s^2 mag %.3f uT\n",
              g_error_a, g_error_m, o_error_a, o_error_m);
  EXPECT_LT(g_error_a, 0.005) << ga;
  EXPECT_LT(g_error_m, 0.005) << gm;
  EXPECT_LT(o_error_a, 0.05) << oa.transpose();
  EXPECT_LT(o_error_m, 0.5) << om.transpose();

  // Active: the IMU frames (between sessions) are calibrated.
  for (int id : {accel_id, mag_id}) {
    r = api("POST", "/api/v1/calibrations/" + std::to_string(id) + "/activate");
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_TRUE(json::parse(r.body)["active"].get<bool>());
  }
  EXPECT_EQ(api("POST", "/api/v1/calibrations/99/activate").status, 404);
  ASSERT_EQ(api("PUT", "/api/v1/simulation/imu", R"({"up":[0.3,-0.2,0.93],"heading_deg":70})").status, 200);
  watch.send(only("imu"));
  watch.read_for(1500ms);  // the frames of before the pose (the watermark holds them 250 ms)
  const auto [a_after, m_after] = imu_magnitudes(watch, 1500ms);
  std::printf("|a| at rest: %.3f %% off g before, %.3f %% after; |m| %.2f %% off the field after\n",
              100.0 * (a_before / kG - 1.0), 100.0 * (a_after / kG - 1.0), 100.0 * (m_after / kField_uT - 1.0));
  EXPECT_LT(std::abs(a_after / kG - 1.0), 0.005) << a_after;
  EXPECT_LT(std::abs(m_after / kField_uT - 1.0), 0.02) << m_after;

  // The next session takes them; no calibration during it.
  ASSERT_EQ(api("DELETE", "/api/v1/simulation/imu").status, 200);
  r = api("POST", "/api/v1/sessions", R"({"athlete":{"name":"Ann","age_years":30}})");
  ASSERT_EQ(r.status, 201) << r.body;
  const json session = json::parse(r.body);
  EXPECT_EQ(session["calibration"]["accel"]["id"], accel_id) << session.dump();
  EXPECT_EQ(session["calibration"]["mag"]["id"], mag_id) << session.dump();
  EXPECT_EQ(api("POST", "/api/v1/calibrations", R"({"field_uT":50,"inclination_deg":60})").status, 409);
  EXPECT_EQ(api("POST", "/api/v1/calibrations/" + std::to_string(accel_id) + "/activate").status, 409);
  EXPECT_EQ(api("POST", "/api/v1/sessions/" + std::to_string(session["id"].get<int>()) + "/stop").status, 200);

  // An offline calibration (physio calibrate's JSON) is stored, not active; garbage is not.
  r = api("POST", "/api/v1/calibrations/import", accel["calibration"].dump());
  ASSERT_EQ(r.status, 201) << r.body;
  EXPECT_FALSE(json::parse(r.body)["active"].get<bool>());
  r = api("POST", "/api/v1/calibrations/import", R"({"sensor":"accel","G":[[1,0,0]]})");
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_NE(r.body.find("not a calibration"), std::string::npos) << r.body;
}

TEST(PhysiodCalibration, TheSimulationControlIsNotThereWithRealDevices) {
  TempDir dir;
  // A gateway with no IMU on its bus: the daemon runs, the control is absent.
  write_file(dir.path() / "c.json", R"({"imu":{"i2c_bus":"/dev/i2c-physiod-none"},"gas":{"port":"/dev/null-physiod"}})");
  Process daemon({PHYSIOD_BIN, "--config", (dir.path() / "c.json").string(), "--db", (dir.path() / "s.db").string(),
                  "--listen", "127.0.0.1:0"});
  const std::string url = daemon_url(daemon);
  ASSERT_FALSE(url.empty()) << daemon.output();
  const TokenApi api(port_of(url), daemon_token(dir.path()));
  const RawReply r = api("PUT", "/api/v1/simulation/imu", R"({"up":[0,0,1]})");
  EXPECT_EQ(r.status, 404) << r.body;
  EXPECT_NE(r.body.find("not simulated"), std::string::npos) << r.body;
}

}  // namespace
}  // namespace physiod::test
