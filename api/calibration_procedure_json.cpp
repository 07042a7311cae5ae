// The calibration routes' wire form (see calibration_procedure_json.h).
#include "api/calibration_procedure_json.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "api/body_fields.h"
#include "model/calibration/calibration_types.h"
#include "model/common/units.h"

namespace physiod::api {
namespace {

namespace cal = calibration;
using ordered_json = nlohmann::ordered_json;

// The ranges of `physio calibrate`'s options (daemon/cli/calibrate.cpp), the same checks.
constexpr NumberRange kLat{"lat", -90.0, 90.0};
constexpr NumberRange kLon{"lon", -360.0, 360.0};
constexpr NumberRange kAlt{"alt_m", -1000.0, 850000.0};
constexpr NumberRange kField{"field_uT", 1.0, 100.0};
constexpr NumberRange kInclination{"inclination_deg", -90.0, 90.0};
constexpr NumberRange kGravity{"g_mps2", 9.7, 9.9};
// A hold of half a second still averages ~500 samples at the chip's rate, enough for the
// mean; beyond 10 s an operator holding the device by hand tires and moves.
constexpr NumberRange kHold{"hold_s", 0.5, 10.0};
constexpr std::size_t kDateBytes = 10;  // YYYY-MM-DD
constexpr NumberRange kPose{"pose", 1.0, 1000.0};
constexpr NumberRange kHeading{"heading_deg", -360.0, 360.0};

ordered_json vector_json(const Eigen::Vector3d& v) { return ordered_json::array({v(0), v(1), v(2)}); }

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}
std::string percent(double fraction) { return fixed(100.0 * fraction, 2) + " %"; }

std::string_view run_word(ProcedureRun r) {
  switch (r) {
    case ProcedureRun::running: return "running";
    case ProcedureRun::cancelled: return "cancelled";
    case ProcedureRun::stored: return "stored";
  }
  return "?";
}

ordered_json result_json(const cal::CalibrationResult& r) {
  ordered_json j;
  j["method"] = cal::method_name(r.calibration.method, r.calibration.sensor);
  j["status"] = cal::to_string(r.status);
  j["accepted"] = r.quality.accepted;
  j["failures"] = r.quality.failures;
  j["magnitude_sd_before"] = r.quality.before.sd;  // fraction of the mean
  j["magnitude_sd_after"] = r.quality.after.sd;    // fraction of the reference
  if (r.calibration.sensor == cal::Sensor::mag) j["inclination_error_rms_deg"] = r.quality.inclination_error_rms_deg;
  return j;
}

}  // namespace

std::variant<ProcedureRequest, BodyError> parse_procedure_request(std::string_view body) {
  const auto parsed = parse_body_object(body);
  if (const BodyError* e = std::get_if<BodyError>(&parsed)) return *e;
  const nlohmann::json& j = std::get<nlohmann::json>(parsed);
  if (std::optional<BodyError> e = refuse_unknown_members(
          j, {"lat", "lon", "alt_m", "date", "field_uT", "inclination_deg", "g_mps2", "hold_s"}, ""))
    return *e;
  ProcedureRequest r;
  ReferenceRequest& ref = r.reference;
  for (const auto& [range, out] : {std::pair{&kLat, &ref.lat_deg}, std::pair{&kLon, &ref.lon_deg},
                                   std::pair{&kAlt, &ref.alt_m}, std::pair{&kField, &ref.field_uT},
                                   std::pair{&kInclination, &ref.inclination_deg}, std::pair{&kGravity, &ref.g_mps2},
                                   std::pair{&kHold, &r.hold_s}})
    if (std::optional<BodyError> e = read_number(j, *range, "", *out)) return *e;
  if (j.contains("date")) {
    std::string date;
    if (std::optional<BodyError> e = read_text(j, "date", "", kDateBytes, kDateBytes, true, date)) return *e;
    ref.date = date;
  }
  const std::string inconsistent =
      reference_request_error(ref, {"lat", "lon", "alt_m", "date", "field_uT", "inclination_deg", "g_mps2"});
  if (!inconsistent.empty()) return impossible_error(inconsistent);
  if (!ref.lat_deg && !ref.field_uT)
    return impossible_error(
        "the procedure calibrates the magnetometer too, which needs the local field: lat/lon (WMM-2025) or "
        "field_uT/inclination_deg");
  return r;
}

std::variant<int, BodyError> parse_retry_pose(std::string_view body) {
  const auto parsed = parse_body_object(body);
  if (const BodyError* e = std::get_if<BodyError>(&parsed)) return *e;
  const nlohmann::json& j = std::get<nlohmann::json>(parsed);
  if (std::optional<BodyError> e = refuse_unknown_members(j, {"pose"}, "")) return *e;
  std::optional<int> pose;
  if (std::optional<BodyError> e = read_whole(j, kPose, "", pose)) return *e;
  if (!pose) return shape_error("member 'pose' (the pose to take again, from 1) is required");
  return *pose;
}

std::variant<SimulatedPose, BodyError> parse_simulated_pose(std::string_view body) {
  const auto parsed = parse_body_object(body);
  if (const BodyError* e = std::get_if<BodyError>(&parsed)) return *e;
  const nlohmann::json& j = std::get<nlohmann::json>(parsed);
  if (std::optional<BodyError> e = refuse_unknown_members(j, {"up", "heading_deg"}, "")) return *e;
  const auto up = j.find("up");
  if (up == j.end() || !up->is_array() || up->size() != 3)
    return shape_error("member 'up' must be an array of 3 numbers (the up direction in the sensor frame)");
  SimulatedPose p;
  for (int k = 0; k < 3; ++k) {
    const nlohmann::json& v = (*up)[static_cast<std::size_t>(k)];
    if (!v.is_number()) return shape_error("member 'up' must be an array of 3 numbers");
    p.up(k) = v.get<double>();
  }
  if (!p.up.allFinite() || !(p.up.norm() > 1e-6)) return impossible_error("member 'up' must be a direction (not 0)");
  p.up.normalize();
  std::optional<double> heading;
  if (std::optional<BodyError> e = read_number(j, kHeading, "", heading)) return *e;
  p.heading_deg = heading.value_or(0.0);
  return p;
}

std::string procedure_verdict(const cal::Progress& p) {
  if (p.state == cal::ProcedureState::failed) return "Calibration failed: " + p.message + ". Start it again.";
  if (p.state != cal::ProcedureState::done || !p.accel || !p.mag) return {};
  const cal::CalibrationResult& a = *p.accel;
  const cal::CalibrationResult& m = *p.mag;
  if (a.quality.accepted && m.quality.accepted)
    return "Calibration good: gravity reads steady within " + percent(a.quality.after.sd) + " (was " +
           percent(a.quality.before.sd) + "), the field within " + percent(m.quality.after.sd) + " (was " +
           percent(m.quality.before.sd) + "), its dip within " + fixed(m.quality.inclination_error_rms_deg, 1) +
           " deg. Make it active to use it in the next sessions.";
  std::string why;
  for (const auto* r : {&a, &m})
    for (const std::string& f : r->quality.failures)
      why += (why.empty() ? "" : "; ") + std::string(r == &a ? "accelerometer: " : "magnetometer: ") + f;
  return "Calibration not accepted: " + why + ". Repeat the poses (retry) or start again.";
}

ordered_json procedure_json(const ProcedureStatus& s) {
  const cal::Progress& p = s.progress;
  ordered_json j;
  j["state"] = s.run == ProcedureRun::running ? std::string(cal::to_string(p.state)) : std::string(run_word(s.run));
  j["poses"] = p.total;
  j["accepted"] = p.accepted;
  j["skipped"] = p.skipped;
  j["coverage"] = p.coverage;
  if (p.pose >= 0 && s.run == ProcedureRun::running) {
    ordered_json target;
    target["pose"] = p.pose + 1;
    target["text"] = p.target_text;
    target["up"] = vector_json(p.target_up);
    target["heading_deg"] = p.target_heading_deg ? ordered_json(*p.target_heading_deg) : ordered_json(nullptr);
    j["target"] = std::move(target);
    j["angle_to_go_deg"] = p.angle_to_go_deg;
    j["heading_to_go_deg"] = p.heading_to_go_deg ? ordered_json(*p.heading_to_go_deg) : ordered_json(nullptr);
    j["hold_progress"] = p.hold_progress;
    j["still"] = p.still;
  }
  const cal::ProcedureEvent& e = p.last_event;
  if (e.kind != cal::EventKind::none) {
    ordered_json event{{"kind", cal::to_string(e.kind)}, {"sequence", e.sequence}, {"t_s", e.t_s}};
    if (e.pose >= 0) event["pose"] = e.pose + 1;
    if (!e.reason.empty()) event["reason"] = e.reason;
    if (e.kind == cal::EventKind::pose_accepted) event["angle_deg"] = e.angle_deg;
    j["event"] = std::move(event);
  }
  if (p.accel) j["accel"] = result_json(*p.accel);
  if (p.mag) j["mag"] = result_json(*p.mag);
  if (!p.message.empty()) j["message"] = p.message;
  if (const std::string v = procedure_verdict(p); !v.empty()) j["verdict"] = v;
  j["reference"] = {{"field_uT", s.reference.values.field_uT},
                    {"inclination_deg", s.reference.values.inclination_rad * kDegPerRad},
                    {"g_mps2", s.reference.values.g_mps2},
                    {"source", s.reference.source}};
  if (!s.stored.empty()) {
    ordered_json ids = ordered_json::array();
    for (const CalibrationView& c : s.stored) ids.push_back(c.id);
    j["stored"] = std::move(ids);
  }
  return j;
}

ordered_json procedure_frame_json(const ProcedureStatus& s) {
  ordered_json frame{{"class", "calibration"}};
  frame.update(procedure_json(s));
  return frame;
}

nlohmann::json to_json(const CalibrationView& c) {
  nlohmann::json stored = nlohmann::json::parse(c.json, nullptr, false);
  nlohmann::json j{{"id", c.id}, {"created_utc", c.created_utc}, {"active", c.active}};
  j["sensor"] = stored.is_object() && stored.contains("sensor") ? stored["sensor"] : nlohmann::json(nullptr);
  j["calibration"] = stored.is_discarded() ? nlohmann::json(nullptr) : stored;
  return j;
}

nlohmann::json to_json(const std::vector<CalibrationView>& list) {
  nlohmann::json out = nlohmann::json::array();
  for (const CalibrationView& c : list) out.push_back(to_json(c));
  return {{"calibrations", std::move(out)}};
}

}  // namespace physiod::api
