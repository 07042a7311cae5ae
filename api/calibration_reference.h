// The local references a calibration is judged against (model/calibration
// calibration_types.h Reference), from where the gateway is or from a stated field: one
// reading for `physio calibrate`'s options and the REST procedure's body
// (POST /api/v1/calibrations).
//   - a location (lat, lon, optional altitude and date): g is WGS-84 normal gravity there
//     (model/geomag/gravity.h), F and I come from WMM-2025 on the date (model/geomag/wmm.h;
//     default: today, UTC);
//   - a stated field (field_uT and inclination_deg, optional g_mps2, default 9.80665);
//   - neither: standard gravity alone (enough for an accelerometer; a magnetometer
//     calibration needs a field and says so).
#pragma once

#include <optional>
#include <string>
#include <variant>

#include "api/calibration_json.h"

namespace physiod::api {

struct ReferenceRequest {
  std::optional<double> lat_deg, lon_deg, alt_m;  // a location
  std::optional<std::string> date;                 // YYYY-MM-DD, with a location
  std::optional<double> field_uT, inclination_deg, g_mps2;  // a stated field
};

// Why a request is inconsistent ("give the location or the field, not both"), as a
// sentence naming the members by `names` (the CLI's "--lat", the body's "lat"); empty when
// it is consistent. Ranges are the caller's (each member's own).
struct ReferenceNames {
  std::string lat, lon, alt_m, date, field_uT, inclination_deg, g_mps2;
};
std::string reference_request_error(const ReferenceRequest& r, const ReferenceNames& names);

// The reference, or why it cannot be had (a bad date, a location outside WMM's validity).
// `today`: the date used when a location comes without one (YYYY-MM-DD).
std::variant<CalibrationReference, std::string> reference_of(const ReferenceRequest& r, const std::string& today);

// Today's date in UTC, YYYY-MM-DD.
std::string today_utc_date();

}  // namespace physiod::api
