// Routing cost of the health endpoint and of a static file lookup (no sockets).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "api/router.h"

namespace {

using namespace physiod::api;

class StubBackend final : public Backend {
 public:
  HealthReport health() const override { return {"0", 1.0, {"db", "open", 1, "wal", true, "ok"}, {}}; }
  SessionReply start_session(const SessionStart&) override { return {Outcome::conflict, "none here", {}}; }
  SessionReply stop_session(std::int64_t) override { return {Outcome::not_found, "none here", {}}; }
  SessionReply session(std::int64_t) const override { return {Outcome::not_found, "none here", {}}; }
  SessionPage sessions(const SessionQuery&) const override { return {}; }
  SessionReply delete_session(std::int64_t) override { return {Outcome::not_found, "none here", {}}; }
  MarkerReply add_marker(std::int64_t, const MarkerRequest&) override { return {Outcome::not_found, "none here", {}}; }
  ExportReply export_session(std::int64_t, SessionExport) const override { return {Outcome::not_found, "none here"}; }
  StreamedExport export_imu(std::int64_t, ImuFormat) const override { return {Outcome::not_found, "none here"}; }
  std::vector<AthleteView> athletes() const override { return {}; }
  AthleteReply create_athlete(const AthleteFields&) override { return {Outcome::conflict, "none here", {}}; }
  AthleteReply athlete(std::int64_t) const override { return {Outcome::not_found, "none here", {}}; }
  AthleteReply update_athlete(std::int64_t, const AthleteFields&) override { return {Outcome::not_found, "none here", {}}; }
  AthleteReply delete_athlete(std::int64_t, bool) override { return {Outcome::not_found, "none here", {}}; }
  ExportReply export_athlete(std::int64_t) const override { return {Outcome::not_found, "none here"}; }
  ProcedureReply start_calibration(const ProcedureRequest&) override { return {Outcome::conflict, "none here", {}}; }
  ProcedureReply calibration_procedure() const override { return {Outcome::not_found, "none here", {}}; }
  ProcedureReply command_calibration(ProcedureCommand, std::optional<int>) override {
    return {Outcome::conflict, "none here", {}};
  }
  std::vector<CalibrationView> calibrations() const override { return {}; }
  CalibrationReply calibration(std::int64_t) const override { return {Outcome::not_found, "none here", {}}; }
  CalibrationReply activate_calibration(std::int64_t) override { return {Outcome::not_found, "none here", {}}; }
  CalibrationReply import_calibration(const std::string&) override { return {Outcome::unprocessable, "none here", {}}; }
  SimulationReply hold_simulated_imu(const std::optional<SimulatedPose>&) override {
    return {Outcome::not_found, "none here"};
  }
  ExportReply refit_model(std::int64_t, const RefitRequest&) const override { return {Outcome::not_found, "none here"}; }
};

void BM_RouteHealth(benchmark::State& state) {
  StubBackend backend;
  const StaticFiles files(std::filesystem::temp_directory_path());
  const Request req{http::verb::get, "/api/v1/health", 11};
  for (auto _ : state) benchmark::DoNotOptimize(route(req, RouteContext{backend, files}, Caller{true}));
}
BENCHMARK(BM_RouteHealth);

}  // namespace
