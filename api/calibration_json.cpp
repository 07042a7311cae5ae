// Calibration JSON (see the header).
#include "api/calibration_json.h"

#include <cmath>
#include <numbers>

#include "api/json_text.h"
#include "model/common/units.h"

namespace physiod::api {
namespace {

namespace cal = calibration;
using nlohmann::json;
using nlohmann::ordered_json;

ordered_json figure(double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(nullptr); }

ordered_json stats_json(const cal::MagnitudeStats& s) {
  return {{"max", figure(s.max)}, {"min", figure(s.min)}, {"range", figure(s.range)},
          {"sd", figure(s.sd)},   {"quartile_difference", figure(s.quartile_difference)},
          {"mad", figure(s.mad)}, {"mav", figure(s.mav)}};
}

std::string_view calibrated_units(cal::Sensor s) { return s == cal::Sensor::mag ? "uT" : "m/s^2"; }

}  // namespace

ordered_json calibration_to_json(const cal::CalibrationResult& r, const CalibrationReference& ref,
                                 std::size_t observations, std::string_view software) {
  const cal::Calibration& c = r.calibration;
  ordered_json j;
  j["sensor"] = cal::to_string(c.sensor);
  j["method"] = cal::method_name(c.method, c.sensor);
  j["requested_method"] = cal::method_name(r.requested, c.sensor);
  j["status"] = cal::to_string(r.status);
  j["message"] = r.message;
  ordered_json g = ordered_json::array();
  for (int i = 0; i < 3; ++i) g.push_back({figure(c.G(i, 0)), figure(c.G(i, 1)), figure(c.G(i, 2))});
  j["G"] = std::move(g);
  j["o"] = {figure(c.o(0)), figure(c.o(1)), figure(c.o(2))};
  j["convention"] = "v_cal = G*v_raw + o";
  j["units"] = {{"raw", c.raw_units}, {"calibrated", calibrated_units(c.sensor)}};
  j["reference"] = {{"field_uT", figure(ref.values.field_uT)},
                    {"inclination_deg", figure(ref.values.inclination_rad * kDegPerRad)},
                    {"g_mps2", figure(ref.values.g_mps2)},
                    {"source", ref.source}};
  const cal::Quality& q = r.quality;
  ordered_json quality;
  quality["observations"] = observations;
  quality["iterations"] = r.iterations;
  quality["before"] = stats_json(q.before);
  quality["after"] = stats_json(q.after);
  quality["residual_rms"] = figure(q.residual_rms);
  if (c.sensor == cal::Sensor::mag) {
    quality["inclination_error_mean_deg"] = figure(q.inclination_error_mean_deg);
    quality["inclination_error_rms_deg"] = figure(q.inclination_error_rms_deg);
  }
  if (q.heading_rms_deg) quality["heading_rms_deg"] = figure(*q.heading_rms_deg);
  quality["condition_number"] = figure(q.condition_number);
  quality["accepted"] = q.accepted;
  quality["failures"] = q.failures;
  j["quality"] = std::move(quality);
  j["software"] = software;
  return j;
}

namespace {

struct Invalid {
  std::string message;
};

const json& need(const json& obj, std::string_view key) {
  const auto it = obj.find(key);
  if (it == obj.end()) throw Invalid{"member '" + std::string(key) + "' is missing"};
  return *it;
}

Eigen::Vector3d vector3(const json& v, const std::string& what) {
  if (!v.is_array() || v.size() != 3) throw Invalid{"member '" + what + "' must be an array of 3 numbers"};
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
      throw Invalid{"member '" + what + "' must be an array of 3 finite numbers"};
    out(i) = v[i].get<double>();
  }
  return out;
}

cal::Sensor sensor_of(const json& v) {
  if (v == "accel") return cal::Sensor::accel;
  if (v == "mag") return cal::Sensor::mag;
  throw Invalid{"member 'sensor' must be \"accel\" or \"mag\" (is " + json_text(v) + ")"};
}

cal::Method method_of(const json& v, cal::Sensor s) {
  for (const cal::Method m : {cal::Method::magnitude6, cal::Method::magnitude9, cal::Method::ellipsoid9,
                              cal::Method::ical6, cal::Method::ical9, cal::Method::ical12, cal::Method::combined})
    if (v.is_string() && v.get<std::string>() == cal::method_name(m, s)) return m;
  throw Invalid{"member 'method' is not a " + std::string(cal::to_string(s)) + " calibration method (is " + json_text(v) + ")"};
}

cal::Calibration read(const json& j) {
  if (!j.is_object()) throw Invalid{"a calibration must be a JSON object"};
  cal::Calibration c;
  c.sensor = sensor_of(need(j, "sensor"));
  c.method = method_of(need(j, "method"), c.sensor);
  if (const json& conv = need(j, "convention"); conv != "v_cal = G*v_raw + o")
    throw Invalid{"member 'convention' must be \"v_cal = G*v_raw + o\" (is " + json_text(conv) + ")"};
  const json& g = need(j, "G");
  if (!g.is_array() || g.size() != 3) throw Invalid{"member 'G' must be 3 rows of 3 numbers"};
  for (int i = 0; i < 3; ++i) c.G.row(i) = vector3(g[i], "G[" + std::to_string(i) + "]").transpose();
  c.o = vector3(need(j, "o"), "o");
  const json& units = need(j, "units");
  if (!units.is_object() || !units.contains("raw") || !units["raw"].is_string())
    throw Invalid{"member 'units.raw' must be a string"};
  c.raw_units = units["raw"].get<std::string>();
  return c;
}

}  // namespace

CalibrationJson parse_calibration_json(std::string_view text) {
  CalibrationJson out;
  auto parsed = parse_json(text);
  if (const std::string* error = std::get_if<std::string>(&parsed)) {
    out.message = "not JSON: " + *error;
    return out;
  }
  try {
    out.calibration = read(std::get<json>(parsed));
    out.ok = true;
  } catch (const Invalid& e) {
    out.message = e.message;
  }
  return out;
}

}  // namespace physiod::api
