// Paged reads of a session's rows.
#include "db/session_reader.h"

#include <string>

#include "db/appender.h"

namespace physiod::db {
namespace {

// One read transaction around one SELECT page; a deferred BEGIN takes the read snapshot
// at the first SELECT and COMMIT releases it (https://sqlite.org/lang_transaction.html).
template <class Row, class ReadRow>
std::vector<Row> read_page(const Database& db, const std::string& sql, std::int64_t session_id, std::int64_t after_seq,
                           std::size_t max_rows, ReadRow&& read_row) {
  std::vector<Row> out;
  if (max_rows == 0) return out;
  Statement begin(db.handle(), "BEGIN");
  begin.run();
  try {
    auto s = db.prepare(sql);
    s.bind(1, session_id).bind(2, after_seq).bind(3, static_cast<std::int64_t>(max_rows));
    while (s.step()) out.push_back(read_row(s));
  } catch (...) {
    sqlite3_exec(db.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  Statement(db.handle(), "COMMIT").run();
  return out;
}

BreathVerdict verdict_from_text(const std::string& s, const Database& db) {
  if (s == "kept") return BreathVerdict::kept;
  if (s == "outlier") return BreathVerdict::outlier;
  if (s == "invalid") return BreathVerdict::invalid;
  throw DbError("database " + db.path().string() + ": unknown breath verdict '" + s + "'");
}

ModelOutput output_from_text(const std::string& s, const Database& db) {
  if (s == "vo2") return ModelOutput::vo2;
  if (s == "vco2") return ModelOutput::vco2;
  throw DbError("database " + db.path().string() + ": unknown model output '" + s + "'");
}

template <class Row>
void for_each(const Database& db, std::size_t rows_per_read,
              const std::function<std::vector<Row>(std::int64_t after)>& page,
              const std::function<void(const Row&)>& fn) {
  if (rows_per_read == 0)
    throw DbError("database " + db.path().string() + ": a paged read needs at least one row per page");
  std::int64_t after = 0;
  for (;;) {
    const std::vector<Row> rows = page(after);
    if (rows.empty()) return;
    for (const Row& r : rows) fn(r);
    after = rows.back().seq;
  }
}

}  // namespace

std::vector<StoredBreath> read_breaths(const Database& db, std::int64_t session_id, std::int64_t after_seq,
                                       std::size_t max_rows) {
  return read_page<StoredBreath>(
      db,
      "SELECT session_id, seq, t_s, analyser_t_s, vo2_ml_min, vco2_ml_min, hr_bpm, rf_bpm, vt_l, ve_l_min, rer, "
      "feo2_pct, feco2_pct, flags, verdict FROM breaths WHERE session_id = ? AND seq > ? ORDER BY seq LIMIT ?",
      session_id, after_seq, max_rows, [&](const Statement& s) {
        StoredBreath b;
        b.session_id = s.column_int(0);
        b.seq = s.column_int(1);
        b.t_s = s.column_double(2);
        b.analyser_t_s = s.column_optional_double(3);
        b.vo2_ml_min = s.column_optional_double(4);
        b.vco2_ml_min = s.column_optional_double(5);
        b.hr_bpm = s.column_optional_double(6);
        b.rf_bpm = s.column_optional_double(7);
        b.vt_l = s.column_optional_double(8);
        b.ve_l_min = s.column_optional_double(9);
        b.rer = s.column_optional_double(10);
        b.feo2_pct = s.column_optional_double(11);
        b.feco2_pct = s.column_optional_double(12);
        b.flags = split_flags(s.column_text(13));
        b.verdict = verdict_from_text(s.column_text(14), db);
        return b;
      });
}

std::vector<StoredEvent> read_events(const Database& db, std::int64_t session_id, std::int64_t after_seq,
                                     std::size_t max_rows) {
  return read_page<StoredEvent>(
      db,
      "SELECT session_id, seq, t_s, class, payload_json FROM events WHERE session_id = ? AND seq > ? "
      "ORDER BY seq LIMIT ?",
      session_id, after_seq, max_rows, [](const Statement& s) {
        return StoredEvent{s.column_int(0), s.column_int(1), s.column_double(2), s.column_text(3), s.column_text(4)};
      });
}

std::vector<StoredImuChunk> read_imu_chunks(const Database& db, std::int64_t session_id, std::int64_t after_seq,
                                            std::size_t max_rows) {
  return read_page<StoredImuChunk>(
      db,
      "SELECT session_id, seq, t_s, format_version, sample_count, blob FROM imu_chunks WHERE session_id = ? "
      "AND seq > ? ORDER BY seq LIMIT ?",
      session_id, after_seq, max_rows, [](const Statement& s) {
        StoredImuChunk c;
        c.session_id = s.column_int(0);
        c.seq = s.column_int(1);
        c.t_s = s.column_double(2);
        c.format_version = static_cast<std::uint16_t>(s.column_int(3));
        c.sample_count = static_cast<std::uint32_t>(s.column_int(4));
        const auto blob = s.column_blob(5);
        c.blob.assign(blob.begin(), blob.end());
        return c;
      });
}

std::vector<StoredSnapshot> read_snapshots(const Database& db, std::int64_t session_id, std::int64_t after_seq,
                                           std::size_t max_rows) {
  return read_page<StoredSnapshot>(
      db,
      "SELECT session_id, seq, t_s, output, json FROM model_snapshots WHERE session_id = ? AND seq > ? "
      "ORDER BY seq LIMIT ?",
      session_id, after_seq, max_rows, [&](const Statement& s) {
        return StoredSnapshot{s.column_int(0), s.column_int(1), s.column_double(2),
                              output_from_text(s.column_text(3), db), s.column_text(4)};
      });
}

std::vector<StoredModel> read_models(const Database& db, std::int64_t session_id, std::int64_t after_seq,
                                     std::size_t max_rows) {
  return read_page<StoredModel>(
      db,
      "SELECT session_id, seq, output, kind, json, options_json FROM models WHERE session_id = ? AND seq > ? "
      "ORDER BY seq LIMIT ?",
      session_id, after_seq, max_rows, [&](const Statement& s) {
        return StoredModel{s.column_int(0),  s.column_int(1),  output_from_text(s.column_text(2), db),
                           s.column_text(3), s.column_text(4), s.column_text(5)};
      });
}

void for_each_breath(const Database& db, std::int64_t session_id, const std::function<void(const StoredBreath&)>& fn,
                     std::size_t rows_per_read) {
  for_each<StoredBreath>(
      db, rows_per_read, [&](std::int64_t after) { return read_breaths(db, session_id, after, rows_per_read); }, fn);
}

void for_each_event(const Database& db, std::int64_t session_id, const std::function<void(const StoredEvent&)>& fn,
                    std::size_t rows_per_read) {
  for_each<StoredEvent>(
      db, rows_per_read, [&](std::int64_t after) { return read_events(db, session_id, after, rows_per_read); }, fn);
}

void for_each_imu_chunk(const Database& db, std::int64_t session_id,
                        const std::function<void(const StoredImuChunk&)>& fn, std::size_t rows_per_read) {
  for_each<StoredImuChunk>(
      db, rows_per_read, [&](std::int64_t after) { return read_imu_chunks(db, session_id, after, rows_per_read); }, fn);
}

void for_each_snapshot(const Database& db, std::int64_t session_id,
                       const std::function<void(const StoredSnapshot&)>& fn, std::size_t rows_per_read) {
  for_each<StoredSnapshot>(
      db, rows_per_read, [&](std::int64_t after) { return read_snapshots(db, session_id, after, rows_per_read); }, fn);
}

void for_each_model(const Database& db, std::int64_t session_id, const std::function<void(const StoredModel&)>& fn,
                    std::size_t rows_per_read) {
  for_each<StoredModel>(
      db, rows_per_read, [&](std::int64_t after) { return read_models(db, session_id, after, rows_per_read); }, fn);
}

std::optional<StoredSnapshot> read_latest_snapshot(const Database& db, std::int64_t session_id, ModelOutput output) {
  auto s = db.prepare(
      "SELECT session_id, seq, t_s, output, json FROM model_snapshots WHERE session_id = ? AND output = ? "
      "ORDER BY seq DESC LIMIT 1");
  s.bind(1, session_id).bind(2, std::string_view(to_text(output)));
  if (!s.step()) return std::nullopt;
  return StoredSnapshot{s.column_int(0), s.column_int(1), s.column_double(2), output_from_text(s.column_text(3), db),
                        s.column_text(4)};
}

std::optional<StoredGrid> read_grid(const Database& db, std::int64_t session_id) {
  auto s = db.prepare("SELECT session_id, seq, csv FROM session_grids WHERE session_id = ?");
  s.bind(1, session_id);
  if (!s.step()) return std::nullopt;
  return StoredGrid{s.column_int(0), s.column_int(1), s.column_text(2)};
}

}  // namespace physiod::db
