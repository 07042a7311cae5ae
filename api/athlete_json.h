// The wire form of athletes (POST /api/v1/athletes, PUT /api/v1/athletes/{id}, and the
// inline athlete of a session's start) and of a session's markers: bodies read into the
// api's types, every member checked and unknown ones refused (body_fields.h), and the
// views as JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>
#include <variant>

#include "api/backend.h"
#include "api/http_types.h"

namespace physiod::api {

inline constexpr std::string_view kAthletesPath = "/api/v1/athletes";

// {"name": TEXT, "birth_year": N, "age_years": N, "mass_kg": N, "hr_max_bpm": N, "notes": TEXT}:
// name required; the rest optional; a birth year and an age together are refused (which
// one would hold?). `prefix` names the object in messages ("" or "athlete.").
std::variant<AthleteFields, BodyError> parse_athlete_fields(const nlohmann::json& object, std::string_view prefix);
// The same, from a request body (415 when it is not JSON).
std::variant<AthleteFields, BodyError> parse_athlete_body(std::string_view body);

nlohmann::json to_json(const AthleteView& a);
// {"athletes": [athlete, ...]}
nlohmann::json to_json(const std::vector<AthleteView>& athletes);

// {"text": TEXT, "t_s": N}: text required (1 to 500 bytes), t_s optional (>= 0).
std::variant<MarkerRequest, BodyError> parse_marker(std::string_view body);
nlohmann::json to_json(const MarkerView& m);

}  // namespace physiod::api
