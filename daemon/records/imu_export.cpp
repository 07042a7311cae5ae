// The raw IMU download (see imu_export.h).
#include "daemon/records/imu_export.h"

#include <nlohmann/json.hpp>

#include "api/json_text.h"
#include "daemon/session/imu_chunker.h"
#include "db/imu_chunk.h"
#include "db/session_reader.h"
#include "db/session_store.h"
#include "model/text/number_format.h"

namespace physiod::daemon::records {
namespace {

constexpr const char* kCsvHeader =
    "t_s,sequence,accel_x_mps2,accel_y_mps2,accel_z_mps2,gyro_x_rps,gyro_y_rps,gyro_z_rps,mag_x_uT,mag_y_uT,"
    "mag_z_uT,mag_fresh,mag_overflow,temp_c\n";
constexpr double kNsPerS = 1e9;

void append_csv(std::string& out, double t_s, const drivers::imu::ImuSample& s) {
  out += text::shortest(t_s);
  out += ',' + std::to_string(s.sequence);
  for (const Eigen::Vector3d* v : {&s.accel_mps2, &s.gyro_rps, &s.mag_uT})
    for (int k = 0; k < 3; ++k) out += ',' + text::shortest((*v)[k]);
  out += s.mag_fresh ? ",1" : ",0";
  out += s.mag_overflow ? ",1," : ",0,";
  out += text::shortest(s.temp_c);
  out += '\n';
}

void append_ndjson(std::string& out, double t_s, const drivers::imu::ImuSample& s) {
  const auto vec = [](const Eigen::Vector3d& v) { return nlohmann::ordered_json::array({v.x(), v.y(), v.z()}); };
  nlohmann::ordered_json j{{"t_s", t_s}, {"sequence", s.sequence}};
  j["accel_mps2"] = vec(s.accel_mps2);
  j["gyro_rps"] = vec(s.gyro_rps);
  j["mag_uT"] = vec(s.mag_uT);
  j["mag_fresh"] = s.mag_fresh;
  j["mag_overflow"] = s.mag_overflow;
  j["temp_c"] = s.temp_c;
  out += api::json_text(j);
  out += '\n';
}

}  // namespace

api::StreamedExport export_imu(const db::Database& db, std::int64_t id, api::ImuFormat format) {
  api::StreamedExport e;
  const std::optional<db::StoredSession> s = db::find_session(db, id);
  if (!s) {
    e.outcome = api::Outcome::not_found;
    e.message = "no session " + std::to_string(id);
    return e;
  }
  const bool csv = format == api::ImuFormat::csv;
  e.session_state = db::to_text(s->state);
  e.content_type = csv ? "text/csv; charset=utf-8" : "application/x-ndjson";
  e.filename = "session-" + std::to_string(id) + "-imu." + (csv ? "csv" : "ndjson");
  e.next = [&db, id, csv, header = csv, after_seq = std::int64_t{0}]() mutable -> std::optional<std::string> {
    if (header) {
      header = false;
      return std::string(kCsvHeader);
    }
    const std::vector<db::StoredImuChunk> rows = db::read_imu_chunks(db, id, after_seq, 1);
    if (rows.empty()) return std::nullopt;
    after_seq = rows.front().seq;
    const db::ImuChunk chunk = db::decode_imu_chunk(rows.front().blob);
    std::string out;
    out.reserve(chunk.samples.size() * 160);
    for (const db::RawImuSample& raw : chunk.samples) {
      // The stored t_ns is on the session clock already (imu_chunker.h to_raw).
      const drivers::imu::ImuSample sample = session::sample_from(raw, chunk.scale, 0);
      const double t_s = static_cast<double>(sample.t_ns) / kNsPerS;
      if (csv)
        append_csv(out, t_s, sample);
      else
        append_ndjson(out, t_s, sample);
    }
    return out;
  };
  return e;
}

}  // namespace physiod::daemon::records
