// Prepared inserts of the session rows.
#include "db/appender.h"

#include "db/boot_clock.h"
#include "db/imu_chunk.h"

namespace physiod::db {

std::string join_flags(const std::vector<std::string>& flags, const Database& db) {
  std::string out;
  for (const std::string& f : flags) {
    if (f.empty() || f.find('\n') != std::string::npos)
      throw DbError("database " + db.path().string() + ": a breath flag must be one non-empty line, got '" + f + "'");
    if (!out.empty()) out += '\n';
    out += f;
  }
  return out;
}

std::vector<std::string> split_flags(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    out.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

Appender::Appender(const Database& db)
    : db_(db),
      breath_(db.prepare("INSERT INTO breaths (session_id, seq, t_s, analyser_t_s, vo2_ml_min, vco2_ml_min, hr_bpm, "
                         "rf_bpm, vt_l, ve_l_min, rer, feo2_pct, feco2_pct, flags, verdict) "
                         "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")),
      event_(db.prepare("INSERT INTO events (session_id, seq, t_s, class, payload_json) VALUES (?, ?, ?, ?, ?)")),
      imu_(db.prepare("INSERT INTO imu_chunks (session_id, seq, t_s, format_version, sample_count, blob) "
                      "VALUES (?, ?, ?, ?, ?, ?)")),
      snapshot_(db.prepare("INSERT INTO model_snapshots (session_id, seq, t_s, output, json) VALUES (?, ?, ?, ?, ?)")),
      model_(db.prepare("INSERT INTO models (session_id, seq, output, kind, json, options_json) "
                        "VALUES (?, ?, ?, ?, ?, ?)")),
      grid_(db.prepare("INSERT INTO session_grids (session_id, seq, csv) VALUES (?, ?, ?)")),
      // A finished session (stopped, interrupted) keeps its state: a resumed session is one
      // that never left running.
      state_(db.prepare("UPDATE sessions SET state = ?1, ended_utc = coalesce(?2, ended_utc) "
                        "WHERE id = ?3 AND (state = ?1 OR state IN ('running', 'recovering'))")),
      last_seq_(db.prepare("UPDATE sessions SET last_seq = max(last_seq, ?1), "
                           "last_t_s = coalesce(max(last_t_s, ?2), last_t_s, ?2), "
                           "last_commit_utc = strftime('%Y-%m-%dT%H:%M:%SZ', 'now'), "
                           "last_commit_boot_id = ?3, last_commit_monotonic_ns = ?4 WHERE id = ?5")),
      boot_id_(boot_id()) {}

void Appender::append(const StoredBreath& b) {
  breath_.reset();
  breath_.bind(1, b.session_id)
      .bind(2, b.seq)
      .bind(3, b.t_s)
      .bind(4, b.analyser_t_s)
      .bind(5, b.vo2_ml_min)
      .bind(6, b.vco2_ml_min)
      .bind(7, b.hr_bpm)
      .bind(8, b.rf_bpm)
      .bind(9, b.vt_l)
      .bind(10, b.ve_l_min)
      .bind(11, b.rer)
      .bind(12, b.feo2_pct)
      .bind(13, b.feco2_pct)
      .bind(14, join_flags(b.flags, db_))
      .bind(15, std::string_view(to_text(b.verdict)))
      .run();
  raise_last_seq(b.session_id, b.seq, b.t_s);
}

void Appender::append(const StoredEvent& e) {
  event_.reset();
  event_.bind(1, e.session_id).bind(2, e.seq).bind(3, e.t_s).bind(4, e.event_class).bind(5, e.payload_json).run();
  raise_last_seq(e.session_id, e.seq, e.t_s);
}

void Appender::append(const StoredImuChunk& c) {
  // A blob that does not decode, or disagrees with its row, is refused rather than stored:
  // a replay would fail on it much later (decoding one second costs microseconds).
  try {
    const ImuChunk decoded = decode_imu_chunk(c.blob);
    if (c.format_version != kImuChunkFormatVersion || decoded.samples.size() != c.sample_count)
      throw ImuChunkError("the row says format " + std::to_string(c.format_version) + " with " +
                          std::to_string(c.sample_count) + " samples, the blob holds format " +
                          std::to_string(kImuChunkFormatVersion) + " with " + std::to_string(decoded.samples.size()));
  } catch (const ImuChunkError& e) {
    throw DbError("database " + db_.path().string() + ": IMU chunk seq " + std::to_string(c.seq) + " of session " +
                      std::to_string(c.session_id) + " refused: " + e.what(),
                  SQLITE_MISMATCH);
  }
  imu_.reset();
  imu_.bind(1, c.session_id)
      .bind(2, c.seq)
      .bind(3, c.t_s)
      .bind(4, std::int64_t{c.format_version})
      .bind(5, std::int64_t{c.sample_count})
      .bind_blob(6, c.blob)
      .run();
  raise_last_seq(c.session_id, c.seq, c.t_s);
}

void Appender::append(const StoredSnapshot& s) {
  snapshot_.reset();
  snapshot_.bind(1, s.session_id)
      .bind(2, s.seq)
      .bind(3, s.t_s)
      .bind(4, std::string_view(to_text(s.output)))
      .bind(5, s.json)
      .run();
  raise_last_seq(s.session_id, s.seq, s.t_s);
}

void Appender::append(const StoredModel& m) {
  model_.reset();
  model_.bind(1, m.session_id)
      .bind(2, m.seq)
      .bind(3, std::string_view(to_text(m.output)))
      .bind(4, m.kind)
      .bind(5, m.json)
      .bind(6, m.options_json)
      .run();
  raise_last_seq(m.session_id, m.seq, std::nullopt);
}

void Appender::append(const StoredGrid& g) {
  grid_.reset();
  grid_.bind(1, g.session_id).bind(2, g.seq).bind(3, g.csv).run();
  raise_last_seq(g.session_id, g.seq, std::nullopt);
}

void Appender::set_state(std::int64_t session_id, SessionState state, const std::optional<std::string>& ended_utc) {
  state_.reset();
  state_.bind(1, std::string_view(to_text(state)));
  if (ended_utc)
    state_.bind(2, *ended_utc);
  else
    state_.bind_null(2);
  state_.bind(3, session_id).run();
  if (sqlite3_changes(db_.handle()) == 1) return;
  auto now = db_.prepare("SELECT state FROM sessions WHERE id = ?");
  now.bind(1, session_id);
  if (!now.step())
    throw DbError("database " + db_.path().string() + ": no session " + std::to_string(session_id) + " to set to " +
                  to_text(state));
  throw DbError("database " + db_.path().string() + ": session " + std::to_string(session_id) + " is " +
                    now.column_text(0) + " and cannot become " + to_text(state),
                SQLITE_CONSTRAINT);
}

void Appender::raise_last_seq(std::int64_t session_id, std::int64_t seq, std::optional<double> t_s) {
  last_seq_.reset();
  last_seq_.bind(1, seq);
  if (t_s)
    last_seq_.bind(2, *t_s);
  else
    last_seq_.bind_null(2);
  if (boot_id_.empty())
    last_seq_.bind_null(3);
  else
    last_seq_.bind(3, boot_id_);
  last_seq_.bind(4, boot_monotonic_ns()).bind(5, session_id).run();
  if (sqlite3_changes(db_.handle()) != 1)
    throw DbError("database " + db_.path().string() + ": no session " + std::to_string(session_id) +
                  " for the row with seq " + std::to_string(seq));
}

}  // namespace physiod::db
