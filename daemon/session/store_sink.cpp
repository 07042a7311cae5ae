// The pipeline's results into the store (see store_sink.h).
#include "daemon/session/store_sink.h"

#include <chrono>

#include "api/json_text.h"
#include "daemon/imu_json.h"
#include "daemon/session/event_rows.h"
#include "daemon/session/live_model_json.h"
#include "daemon/session/session_json.h"
#include "daemon/session/stored_breath.h"
#include "db/session_store.h"
#include "model/text/utc_time.h"

namespace physiod::daemon::session {

void StoreSink::imu_sample(double, const drivers::imu::ImuSample& sample, const drivers::imu::ImuSample&) {
  if (!chunker_) return;
  // The sample's own t_ns, not the merge's (which may restamp a late item).
  if (const std::optional<db::ImuChunk> c = chunker_->add(sample)) store_chunk(*c);
}

void StoreSink::store_chunk(const db::ImuChunk& chunk) {
  if (session_id_) writer_.push_imu(stored_imu_chunk(chunk, *session_id_, ++seq_));
}

void StoreSink::stride(const phase::StrideEvent& s) { event(event_row(s)); }

void StoreSink::phase_change(const phase::PhaseChange& c) { event(event_row(c)); }

void StoreSink::breath(double t_s, const signal::BreathRecord& b, const BreathCleaning& cleaning) {
  if (!session_id_) return;
  // A value outside the driver's plausible range makes the breath invalid; one outside
  // the live cleaning's band (either output) an outlier; both are stored, neither modelled.
  const db::BreathVerdict verdict = !b.flags.empty()      ? db::BreathVerdict::invalid
                                    : cleaning.outlier() ? db::BreathVerdict::outlier
                                                         : db::BreathVerdict::kept;
  writer_.push(stored_breath(b, *session_id_, ++seq_, t_s, verdict));
}

void StoreSink::device_status(double t_s, const DeviceStatusInput& s) {
  event({t_s, "device", api::json_text(device_status_json(s.device, s.state, s.detail))});
}

void StoreSink::protocol_event(const protocol::ProtocolEvent& e) {
  event(event_row(e));
  // The protocol's 12 minutes are over: the athlete recovers, recorded, until the stop.
  if (e.kind == protocol::EventKind::session_ended && session_id_)
    writer_.push(db::SessionStateChange{*session_id_, db::SessionState::recovering, std::nullopt});
}

void StoreSink::model_snapshot(const LiveSnapshot& s) {
  if (!session_id_) return;
  EventRow row = event_row(s);
  writer_.push(db::StoredSnapshot{*session_id_, ++seq_, row.t_s,
                                  s.output == LiveOutput::vo2 ? db::ModelOutput::vo2 : db::ModelOutput::vco2,
                                  std::move(row.payload_json)});
}

// The zone is a function of the stored breaths and the protocol: not stored again.
void StoreSink::zone(const ZoneReport&) {}

void StoreSink::session_started(std::int64_t session_id, std::int64_t t0_ns, double imu_rate_hz) {
  session_id_ = session_id;
  seq_ = 0;
  chunker_.emplace(t0_ns);
  nlohmann::ordered_json payload = session_json(session_id, "running", 0.0);
  payload["imu_rate_hz"] = imu_rate_hz;  // the detector's rate, which a replay runs it at
  // The daemon's monotonic clock at t_s = 0 (ns): aligns the session with the log and, under
  // --simulate, with the simulators' truth record (daemon/simulation_truth.h).
  payload["clock_ns"] = t0_ns;
  event({0.0, "session", api::json_text(payload)});
}

void StoreSink::session_resumed(const ResumedSession& r) {
  // The rows go on after the last committed one; what was queued but not committed before
  // the stop is lost (at most one commit interval), and the chunks start again at the
  // resume's first sample.
  session_id_ = r.session_id;
  seq_ = r.last_seq;
  chunker_.emplace(r.t0_ns);
  nlohmann::ordered_json payload = resumed_session_json(r);
  payload["clock_ns"] = r.t0_ns;  // as at the start: this process's clock at t_s = 0
  event({r.t_s, "session", api::json_text(payload)});
}

void StoreSink::session_stopped(std::int64_t session_id, double t_s, const std::string& ended_utc,
                                const SessionResults& results) {
  if (session_id_ != session_id) return;
  if (const std::optional<db::ImuChunk> c = chunker_->flush()) store_chunk(*c);
  chunker_.reset();
  event({t_s, "session", api::json_text(session_json(session_id, "stopped", t_s))});
  // The whole-session models, behind the stop and before the state change, so that a
  // session reads as stopped only with its models stored.
  for (const FinalModel& m : results.models)
    writer_.push(db::StoredModel{session_id, ++seq_, m.output == LiveOutput::vo2 ? db::ModelOutput::vo2 : db::ModelOutput::vco2,
                                 db::kWholeSessionModel, api::json_text(final_model_json(m)),
                                 api::json_text(final_options_json(m))});
  // The grid the models were fitted on, so that its export (session.csv) fed to physio fit
  // gives them again.
  if (!results.grid_csv.empty()) writer_.push(db::StoredGrid{session_id, ++seq_, results.grid_csv});
  // A session that stopped by itself (its recovery ended) has no request's time: now.
  writer_.push(db::SessionStateChange{session_id, db::SessionState::stopped,
                                      ended_utc.empty() ? text::utc_text(std::chrono::system_clock::now()) : ended_utc});
  session_id_.reset();
}

void StoreSink::marker(double t_s, const std::string& text) { event(event_row_of_marker(t_s, text)); }

void StoreSink::event(EventRow row) {
  if (!session_id_) return;
  writer_.push(db::StoredEvent{*session_id_, ++seq_, row.t_s, std::move(row.event_class), std::move(row.payload_json)});
}

}  // namespace physiod::daemon::session
