// The "Calibration JSON" of DESIGN.md (`physio calibrate --json`, the REST export, and the
// --accel-cal input of a magnetometer calibration): a calibration result <-> JSON.
//
//   {"sensor":"mag", "method":"combined", "status":"ok", "message":"",
//    "G":[[..],[..],[..]], "o":[..], "convention":"v_cal = G*v_raw + o",
//    "units":{"raw":"counts", "calibrated":"uT"},
//    "reference":{"field_uT":.., "inclination_deg":.., "g_mps2":.., "source":".."},
//    "quality":{"observations":.., "before":{max,min,range,sd,quartile_difference,mad,mav},
//               "after":{..}, "residual_rms":.., "inclination_error_mean_deg":..,
//               "inclination_error_rms_deg":.., "heading_rms_deg":.. (when known),
//               "condition_number":.., "accepted":.., "failures":[".."]},
//    "software":"physiod x.y.z"}
//
// Reading takes what applying a calibration needs (sensor, method, G, o, units.raw) and
// names the first member that is missing or malformed; the quality is not read back.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "model/calibration/calibration_types.h"

namespace physiod::api {

struct CalibrationReference {
  calibration::Reference values;
  std::string source;  // "WMM-2025 at 48.14 N 11.58 E 520 m, 2026-12-14" or "given"
};

nlohmann::ordered_json calibration_to_json(const calibration::CalibrationResult& r, const CalibrationReference& ref,
                                           std::size_t observations, std::string_view software);

struct CalibrationJson {
  bool ok = false;
  std::string message;  // "member 'G' must be 3 rows of 3 numbers"
  calibration::Calibration calibration;
};

CalibrationJson parse_calibration_json(std::string_view text);

}  // namespace physiod::api
