// Stored calibrations (see calibration_records.h).
#include "daemon/records/calibration_records.h"

#include <chrono>

#include "api/calibration_json.h"
#include "api/json_text.h"
#include "db/session_store.h"
#include "model/text/utc_time.h"

namespace physiod::daemon::records {
namespace {

api::CalibrationView view_of(const db::StoredCalibration& c) { return {c.id, c.created_utc, c.active, c.json}; }

std::string now_utc() { return text::utc_text(std::chrono::system_clock::now()); }

std::string not_found(std::int64_t id) { return "no calibration " + std::to_string(id); }

}  // namespace

CalibrationRecords::CalibrationRecords(db::Database& database, std::string software)
    : database_(database), software_(std::move(software)) {}

std::vector<api::CalibrationView> CalibrationRecords::list() const {
  std::vector<api::CalibrationView> out;
  for (const db::StoredCalibration& c : db::list_calibrations(database_)) out.push_back(view_of(c));
  return out;
}

api::CalibrationReply CalibrationRecords::get(std::int64_t id) const {
  const std::optional<db::StoredCalibration> c = db::find_calibration(database_, id);
  if (!c) return {api::Outcome::not_found, not_found(id), {}};
  return {api::Outcome::ok, "", view_of(*c)};
}

api::CalibrationReply CalibrationRecords::import(const std::string& json) {
  const api::CalibrationJson parsed = api::parse_calibration_json(json);
  if (!parsed.ok) return {api::Outcome::unprocessable, "not a calibration: " + parsed.message, {}};
  // Stored as sent (the figures as `physio calibrate` printed them), one line.
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(json);
  const std::int64_t id = db::add_calibration(database_, now_utc(), api::json_text(j));
  return {api::Outcome::created, "", view_of(*db::find_calibration(database_, id))};
}

api::CalibrationReply CalibrationRecords::activate(std::int64_t id) {
  const std::optional<db::StoredCalibration> c = db::find_calibration(database_, id);
  if (!c) return {api::Outcome::not_found, not_found(id), {}};
  const auto applicable = session::applicable_calibration(c->json);
  if (const std::string* why = std::get_if<std::string>(&applicable))
    return {api::Outcome::unprocessable, "calibration " + std::to_string(id) + " " + *why + ": not made active", {}};
  db::activate_calibration(database_, id, now_utc());
  return {api::Outcome::ok, "", view_of(*db::find_calibration(database_, id))};
}

std::vector<api::CalibrationView> CalibrationRecords::store(const calibration::Progress& done,
                                                            const api::CalibrationReference& reference) {
  std::vector<api::CalibrationView> out;
  const std::string created = now_utc();
  for (const auto* r : {&done.accel, &done.mag}) {
    if (!*r) continue;
    const std::string json = api::json_text(api::calibration_to_json(**r, reference, done.accepted, software_));
    const std::int64_t id = db::add_calibration(database_, created, json);
    out.push_back(view_of(*db::find_calibration(database_, id)));
  }
  return out;
}

session::CalibrationInUse CalibrationRecords::active() const { return choose_active_calibration(database_).in_use; }

session::CalibrationChoice choose_active_calibration(const db::Database& database) {
  const auto offered = [&database](std::string_view sensor) -> std::optional<session::OfferedCalibration> {
    const std::optional<db::StoredCalibration> c = db::active_calibration(database, sensor);
    if (!c) return std::nullopt;
    return session::OfferedCalibration{c->id, c->json};
  };
  return session::choose_calibration(offered("accel"), offered("mag"));
}

}  // namespace physiod::daemon::records
