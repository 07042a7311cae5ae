// The wire form of the session routes: the POST /api/v1/sessions body read into a
// SessionStart (every field checked, the message naming it), and a SessionView as JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>

#include "api/backend.h"
#include "api/http_types.h"

namespace physiod::api {

// {"athlete_id": ID} or {"athlete": {athlete fields of athlete_json.h}}, and
// "client_utc": RFC 3339 TEXT: a stored athlete or a new one; a new one needs an age, a
// birth year or a measured HRmax (the protocol's zone is a fraction of HRmax); client_utc optional (the client's clock, taken
// as the session's UTC when the gateway's is not synchronised; years 2025 to 2099). The
// error says which member is wrong and why, with its status (BodyError, http_types.h): 415
// not JSON, 400 not the shape, 422 out of range.
std::variant<SessionStart, BodyError> parse_session_start(std::string_view body);

nlohmann::json to_json(const SessionView& s);

// GET /api/v1/sessions's query: limit (1 to 100, default 20), before (a session id),
// athlete (a name, percent-encoded), from and to (RFC 3339); other parameters (the token)
// are not this route's. A bad one is a 400 naming it.
inline constexpr int kSessionPageDefault = 20;
inline constexpr int kSessionPageMax = 100;
std::variant<SessionQuery, BodyError> parse_session_query(std::string_view raw_query);

// {"sessions": [session, ...], "next_before": ID or null}
nlohmann::json to_json(const SessionPage& page);

inline constexpr std::string_view kSessionsPath = "/api/v1/sessions";

}  // namespace physiod::api
