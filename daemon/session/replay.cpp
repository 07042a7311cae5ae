// A stored session through the stages again (see replay.h).
#include "daemon/session/replay.h"

#include <algorithm>
#include <utility>
#include <nlohmann/json.hpp>

#include "api/json_text.h"
#include "daemon/session/live_model_json.h"
#include "daemon/session/session_stages.h"
#include "daemon/session/stored_inputs.h"
#include "db/session_reader.h"
#include "db/session_store.h"

namespace physiod::daemon::session {
namespace {

// The recomputed rows of the classes a replay compares; everything else is ignored.
class RowRecorder final : public PipelineSink {
 public:
  explicit RowRecorder(std::vector<EventRow>& rows) : rows_(rows) {}
  void imu_sample(double, const drivers::imu::ImuSample&, const drivers::imu::ImuSample&) override { ++imu_samples; }
  void stride(const phase::StrideEvent& s) override { rows_.push_back(event_row(s)); }
  void phase_change(const phase::PhaseChange& c) override { rows_.push_back(event_row(c)); }
  void breath(double, const signal::BreathRecord&, const BreathCleaning&) override { ++breaths; }
  void device_status(double, const DeviceStatusInput&) override {}
  void protocol_event(const protocol::ProtocolEvent& e) override { rows_.push_back(event_row(e)); }
  void zone(const ZoneReport&) override {}
  void model_snapshot(const LiveSnapshot& s) override { rows_.push_back(event_row(s)); }
  void session_started(std::int64_t, std::int64_t, double) override {}
  void session_stopped(std::int64_t, double t_s, const std::string&, const SessionResults& r) override {
    for (const FinalModel& m : r.models) rows_.push_back({t_s, "final_model", api::json_text(final_model_json(m))});
    grid_csv = r.grid_csv;
  }
  void session_resumed(const ResumedSession&) override {}
  void marker(double, const std::string&) override {}  // the coach's: stored, not recomputed

  std::uint64_t imu_samples = 0, breaths = 0;
  std::string grid_csv;

 private:
  std::vector<EventRow>& rows_;
};

bool compared(const std::string& event_class) {
  return event_class == "stride" || event_class == "phase" || event_class == "cue";
}

ReplayResult failure(std::string message) {
  ReplayResult r;
  r.message = std::move(message);
  return r;
}

}  // namespace

std::string_view to_string(ReplayStatus s) {
  switch (s) {
    case ReplayStatus::identical: return "identical";
    case ReplayStatus::prefix: return "prefix";
    case ReplayStatus::different: return "different";
    case ReplayStatus::failed: return "failed";
  }
  return "?";
}

ReplayResult replay_session(const db::Database& db, std::int64_t session_id, Logger& log) {
  const std::optional<db::StoredSession> session = db::find_session(db, session_id);
  if (!session) return failure("no session " + std::to_string(session_id));
  const StoredStartRead read = read_stored_start(db, session_id);
  if (!read.start) return failure(read.message);
  const std::string id_text = "session " + std::to_string(session_id);

  // The stored rows to compare, in the order they were made: events and model snapshots
  // share the session's sequence numbers (store_sink.h).
  ReplayResult result;
  std::vector<std::pair<std::int64_t, EventRow>> stored;
  db::for_each_snapshot(db, session_id,
                        [&](const db::StoredSnapshot& m) { stored.push_back({m.seq, {m.t_s, "model", m.json}}); });
  db::for_each_model(db, session_id, [&](const db::StoredModel& m) {
    if (m.kind == db::kWholeSessionModel) stored.push_back({m.seq, {read.start->stop_t_s.value_or(0.0), "final_model", m.json}});
  });
  db::for_each_event(db, session_id, [&](const db::StoredEvent& e) {
    if (compared(e.event_class)) stored.push_back({e.seq, {e.t_s, e.event_class, e.payload_json}});
  });
  std::sort(stored.begin(), stored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [seq, row] : stored) result.stored.push_back(std::move(row));

  std::vector<EventRow> replayed;
  RowRecorder recorder(replayed);
  SessionStages stages(*read.start->imu_rate_hz, 0, recorder, log);
  const std::string error =
      feed_stored_inputs(db, session_id, *read.start, [&](const MergedInput& m) { stages.process(m); });
  if (!error.empty()) return failure(error);

  result.imu_samples = recorder.imu_samples;
  result.grid_csv = recorder.grid_csv;
  result.breaths = recorder.breaths;
  result.replayed = std::move(replayed);
  const std::size_t common = std::min(result.replayed.size(), result.stored.size());
  for (std::size_t i = 0; i < common && !result.first_difference; ++i)
    if (!(result.replayed[i] == result.stored[i])) result.first_difference = i;
  const bool stopped = session->state == db::SessionState::stopped;
  if (!result.first_difference && result.replayed.size() == result.stored.size()) {
    result.status = ReplayStatus::identical;
  } else if (!result.first_difference && !stopped && result.stored.size() < result.replayed.size()) {
    result.status = ReplayStatus::prefix;
  } else {
    result.status = ReplayStatus::different;
    if (!result.first_difference) result.first_difference = common;
  }
  result.message = id_text + ": " + std::to_string(result.imu_samples) + " IMU samples, " +
                   std::to_string(result.breaths) + " breaths; " + std::to_string(result.replayed.size()) +
                   " rows recomputed, " + std::to_string(result.stored.size()) + " stored: " +
                   std::string(to_string(result.status));
  return result;
}

}  // namespace physiod::daemon::session
