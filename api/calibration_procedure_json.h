// The calibration routes' wire form (POST /api/v1/calibrations and its procedure's
// commands, the stored calibrations, PUT /api/v1/simulation/imu) and the watch's
// "calibration" frame, which is the procedure's state as GET /api/v1/calibrations/procedure
// answers it. Poses are numbered from 1 on the wire (the model's indices are from 0).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "api/backend.h"
#include "api/http_types.h"

namespace physiod::api {

// {"lat", "lon", "alt_m", "date"} or {"field_uT", "inclination_deg", "g_mps2"}, and
// "hold_s": the procedure calibrates the magnetometer too, so the field is required.
std::variant<ProcedureRequest, BodyError> parse_procedure_request(std::string_view body);
// retry's {"pose": N}, N from 1 (the backend checks it against the pose set).
std::variant<int, BodyError> parse_retry_pose(std::string_view body);
// {"up": [x, y, z] (any length but 0), "heading_deg": h}.
std::variant<SimulatedPose, BodyError> parse_simulated_pose(std::string_view body);

// The procedure's state: "state" (the procedure's own while it runs, else "cancelled" or
// "stored"), the target pose (number, words, up vector, heading), the angle still to go,
// the hold's progress, the last event (accepted or refused with the reason), the counts
// and coverage, and once computed each sensor's result and the verdict.
nlohmann::ordered_json procedure_json(const ProcedureStatus& s);
// The same as the watch's frame: {"class": "calibration", ...}.
nlohmann::ordered_json procedure_frame_json(const ProcedureStatus& s);
// The verdict a coach reads once the procedure computed: good (with the figures), not
// accepted (with what to do about it), or failed (why); empty before.
std::string procedure_verdict(const calibration::Progress& p);

nlohmann::json to_json(const CalibrationView& c);
nlohmann::json to_json(const std::vector<CalibrationView>& list);  // {"calibrations": [...]}

}  // namespace physiod::api
