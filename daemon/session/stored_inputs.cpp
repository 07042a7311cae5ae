// A stored session's inputs in time order (see stored_inputs.h).
#include "daemon/session/stored_inputs.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "daemon/session/imu_chunker.h"
#include "daemon/session/stored_breath.h"
#include "db/imu_chunk.h"
#include "db/session_reader.h"
#include "db/session_store.h"
#include "model/text/utc_time.h"

namespace physiod::daemon::session {
namespace {

constexpr double kNsPerS = 1e9;

// The session clock's ns of a stored t_s: live, t_s = (t_ns - t0_ns) * 1e-9 from an
// integer below 2^53, and rounding t_s * 1e9 recovers that integer while the error of
// the two products (about 4e-16 relative) stays below half a nanosecond, i.e. for
// sessions up to about 10^6 s. The round trip is checked to be exact.
std::optional<std::int64_t> session_ns(double t_s) {
  const auto ns = static_cast<std::int64_t>(std::llround(t_s * kNsPerS));
  if (static_cast<double>(ns) * 1e-9 != t_s) return std::nullopt;
  return ns;
}

StoredStartRead refusal(std::string message) { return {std::nullopt, std::move(message)}; }

}  // namespace

StoredStartRead read_stored_start(const db::Database& db, std::int64_t session_id, bool requires_rate) {
  const std::string id_text = "session " + std::to_string(session_id);
  const std::optional<db::StoredSession> session = db::find_session(db, session_id);
  if (!session) return refusal("no " + id_text);
  StoredStart out;
  std::optional<double> rate_hz;
  db::for_each_event(db, session_id, [&](const db::StoredEvent& e) {
    if (e.event_class != "session") return;
    const nlohmann::json p = nlohmann::json::parse(e.payload_json, nullptr, false);
    if (p.is_discarded()) return;
    // The start's event carries the rate; a resume's event does not (store_sink.cpp).
    if (!rate_hz && p.value("state", "") == "running" && p.contains("imu_rate_hz") && p["imu_rate_hz"].is_number())
      rate_hz = p["imu_rate_hz"].get<double>();
    if (p.value("state", "") == "stopped") out.stop_t_s = e.t_s;
  });
  if (!rate_hz && requires_rate)
    return refusal(id_text + " has no start event with its IMU rate: it cannot be run again");
  const nlohmann::json protocol = nlohmann::json::parse(session->session.protocol_json, nullptr, false);
  if (protocol.is_discarded() || !protocol.contains("hr_max_bpm") || !protocol["hr_max_bpm"].is_number())
    return refusal(id_text + " stores no protocol HRmax: it cannot be run again");
  out.imu_rate_hz = rate_hz;
  out.start = SessionControl{SessionControl::Kind::start, session_id, 0, "", {}};
  out.start.software = "physiod " + session->session.software_version;  // as session_manager.cpp gives it
  // Written by text::utc_text, so it reads back; a row that does not leaves the epoch.
  out.start.started_utc = text::parse_utc_text(session->session.started_utc).value_or(std::chrono::system_clock::time_point{});
  out.start.calibration = calibration_from_record(session->session.calibration_json);
  std::optional<db::StoredAthlete> athlete;
  if (session->session.athlete_id) athlete = db::find_athlete(db, *session->session.athlete_id);
  if (athlete) out.start.mass_kg = athlete->athlete.mass_kg;
  // As session_manager.cpp gives them: a measured HRmax, or the age the controller takes
  // its own from (the same number, stored; its events say which).
  if (protocol.value("hr_max_source", "") == "age" && athlete && athlete->athlete.age_years)
    out.start.protocol.age_years = athlete->athlete.age_years;
  else
    out.start.protocol.hr_max_bpm = protocol["hr_max_bpm"].get<double>();
  return {std::move(out), ""};
}

std::string feed_stored_inputs(const db::Database& db, std::int64_t session_id, const StoredStart& start,
                               const std::function<void(const MergedInput&)>& run) {
  const std::string id_text = "session " + std::to_string(session_id);
  TimeMerge merge(0);  // everything is at hand: the order alone matters
  merge.add(start.start);
  std::string error;
  db::for_each_breath(db, session_id, [&](const db::StoredBreath& b) {
    const std::optional<std::int64_t> ns = session_ns(b.t_s);
    if (!ns) {
      if (error.empty()) error = "breath " + std::to_string(b.seq) + "'s t_s is not a whole ns of the session clock";
      return;
    }
    merge.add(BreathInput{breath_record(b, *ns)});
  });
  if (start.stop_t_s) {
    const std::optional<std::int64_t> ns = session_ns(*start.stop_t_s);
    if (!ns) return id_text + "'s stop time is not a whole ns of the session clock";
    merge.add(SessionControl{SessionControl::Kind::stop, session_id, *ns, "", {}});
  }
  if (!error.empty()) return id_text + ": " + error;

  db::for_each_imu_chunk(db, session_id, [&](const db::StoredImuChunk& row) {
    const db::ImuChunk chunk = db::decode_imu_chunk(row.blob);
    if (chunk.samples.empty()) return;
    ImuBatch batch;
    batch.rate_hz = *start.imu_rate_hz;
    for (const db::RawImuSample& raw : chunk.samples) batch.samples.push_back(sample_from(raw, chunk.scale, 0));
    // Everything before this chunk's first sample first: the chunks come in time order.
    merge.release(batch.samples.front().t_ns - 1, run);
    merge.add(std::move(batch));
  });
  merge.release_all(run);
  return "";
}

}  // namespace physiod::daemon::session
