// A stored session through the stages again (see replay.h).
#include "daemon/session/replay.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <nlohmann/json.hpp>

#include "api/json_text.h"
#include "daemon/session/imu_chunker.h"
#include "daemon/session/live_model_json.h"
#include "daemon/session/session_stages.h"
#include "daemon/session/stored_breath.h"
#include "db/imu_chunk.h"
#include "db/session_reader.h"
#include "db/session_store.h"

namespace physiod::daemon::session {
namespace {

constexpr double kNsPerS = 1e9;

// The recomputed rows of the classes a replay compares; everything else is ignored.
class RowRecorder final : public PipelineSink {
 public:
  explicit RowRecorder(std::vector<EventRow>& rows) : rows_(rows) {}
  void imu_sample(double, const drivers::imu::ImuSample&) override { ++imu_samples; }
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

  std::uint64_t imu_samples = 0, breaths = 0;
  std::string grid_csv;

 private:
  std::vector<EventRow>& rows_;
};

bool compared(const std::string& event_class) {
  return event_class == "stride" || event_class == "phase" || event_class == "cue";
}

// The session clock's ns of a stored t_s: live, t_s = (t_ns - t0_ns) * 1e-9 from an
// integer below 2^53, and rounding t_s * 1e9 recovers that integer while the error of
// the two products (about 4e-16 relative) stays below half a nanosecond, i.e. for
// sessions up to about 10^6 s. The replay checks that the round trip is exact.
std::optional<std::int64_t> session_ns(double t_s) {
  const auto ns = static_cast<std::int64_t>(std::llround(t_s * kNsPerS));
  if (static_cast<double>(ns) * 1e-9 != t_s) return std::nullopt;
  return ns;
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
  const std::string id_text = "session " + std::to_string(session_id);

  // The start (its detector rate) and the stop, and the stored rows to compare.
  ReplayResult result;
  std::optional<double> rate_hz, stop_t_s;
  // The compared rows in the order they were made: events and model snapshots share the
  // session's sequence numbers (store_sink.h).
  std::vector<std::pair<std::int64_t, EventRow>> stored;
  db::for_each_snapshot(db, session_id,
                        [&](const db::StoredSnapshot& m) { stored.push_back({m.seq, {m.t_s, "model", m.json}}); });
  db::for_each_model(db, session_id, [&](const db::StoredModel& m) {
    if (m.kind == "whole_session") stored.push_back({m.seq, {0.0, "final_model", m.json}});  // dated at the stop, below
  });
  db::for_each_event(db, session_id, [&](const db::StoredEvent& e) {
    if (compared(e.event_class)) stored.push_back({e.seq, {e.t_s, e.event_class, e.payload_json}});
    if (e.event_class != "session") return;
    const nlohmann::json p = nlohmann::json::parse(e.payload_json, nullptr, false);
    if (p.is_discarded()) return;
    if (p.value("state", "") == "running" && p.contains("imu_rate_hz") && p["imu_rate_hz"].is_number())
      rate_hz = p["imu_rate_hz"].get<double>();
    if (p.value("state", "") == "stopped") stop_t_s = e.t_s;
  });
  for (auto& [seq, row] : stored)
    if (row.event_class == "final_model") row.t_s = stop_t_s.value_or(0.0);
  std::sort(stored.begin(), stored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [seq, row] : stored) result.stored.push_back(std::move(row));
  if (!rate_hz) return failure(id_text + " has no start event with its IMU rate: it cannot be replayed");
  const nlohmann::json protocol = nlohmann::json::parse(session->session.protocol_json, nullptr, false);
  if (protocol.is_discarded() || !protocol.contains("hr_max_bpm") || !protocol["hr_max_bpm"].is_number())
    return failure(id_text + " stores no protocol HRmax: it cannot be replayed");

  std::vector<EventRow> replayed;
  RowRecorder recorder(replayed);
  SessionStages stages(*rate_hz, 0, recorder, log);
  TimeMerge merge(0);  // everything is at hand: the order alone matters
  SessionControl start{SessionControl::Kind::start, session_id, 0, "", {}};
  start.software = "physiod " + session->session.software_version;  // as session_manager.cpp gives it
  std::optional<db::StoredAthlete> athlete;
  if (session->session.athlete_id) athlete = db::find_athlete(db, *session->session.athlete_id);
  if (athlete) start.mass_kg = athlete->athlete.mass_kg;
  // As session_manager.cpp gives them: a measured HRmax, or the age the controller takes
  // its own from (the same number, stored; its events say which).
  if (protocol.value("hr_max_source", "") == "age" && athlete && athlete->athlete.age_years)
    start.protocol.age_years = athlete->athlete.age_years;
  else
    start.protocol.hr_max_bpm = protocol["hr_max_bpm"].get<double>();
  merge.add(start);

  std::string error;
  db::for_each_breath(db, session_id, [&](const db::StoredBreath& b) {
    const std::optional<std::int64_t> ns = session_ns(b.t_s);
    if (!ns) {
      if (error.empty()) error = "breath " + std::to_string(b.seq) + "'s t_s is not a whole ns of the session clock";
      return;
    }
    merge.add(BreathInput{breath_record(b, *ns)});
  });
  if (stop_t_s) {
    const std::optional<std::int64_t> ns = session_ns(*stop_t_s);
    if (!ns) return failure(id_text + "'s stop time is not a whole ns of the session clock");
    merge.add(SessionControl{SessionControl::Kind::stop, session_id, *ns, "", {}});
  }
  if (!error.empty()) return failure(id_text + ": " + error);

  const auto run = [&](const MergedInput& m) { stages.process(m); };
  db::for_each_imu_chunk(db, session_id, [&](const db::StoredImuChunk& row) {
    const db::ImuChunk chunk = db::decode_imu_chunk(row.blob);
    if (chunk.samples.empty()) return;
    ImuBatch batch;
    batch.rate_hz = *rate_hz;
    for (const db::RawImuSample& raw : chunk.samples) batch.samples.push_back(sample_from(raw, chunk.scale, 0));
    // Everything before this chunk's first sample first: the chunks come in time order.
    merge.release(batch.samples.front().t_ns - 1, run);
    merge.add(std::move(batch));
  });
  merge.release_all(run);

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
