// Reading a request body's JSON members: the checks every route's body parser shares, each
// refusal a BodyError (http_types.h) naming the member: 400 for the wrong shape (a member
// missing, of the wrong kind, or unknown), 422 for a value out of its range.
#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "api/http_types.h"

namespace physiod::api {

BodyError shape_error(std::string message);       // 400
BodyError impossible_error(std::string message);  // 422

// The body as a JSON object: 415 when it is not JSON (whatever its Content-Type said),
// 400 when it is JSON but not an object.
std::variant<nlohmann::json, BodyError> parse_body_object(std::string_view body);

// A member the route does not know is refused, not ignored: a client that misspells
// "mass_kg" as "mass" would otherwise store an athlete without a mass and never learn why.
// `prefix` names the object in the message ("athlete." or "").
std::optional<BodyError> refuse_unknown_members(const nlohmann::json& object, std::initializer_list<std::string_view> known,
                                                std::string_view prefix);

struct NumberRange {
  const char* member;
  double lo, hi;
};
// An optional number in [lo, hi]: absent or null leaves out unset.
std::optional<BodyError> read_number(const nlohmann::json& object, const NumberRange& r, std::string_view prefix,
                                     std::optional<double>& out);
// An optional whole number in [lo, hi].
std::optional<BodyError> read_whole(const nlohmann::json& object, const NumberRange& r, std::string_view prefix,
                                    std::optional<int>& out);
// A text of UTF-8 of at most max_bytes (at least min_bytes); absent: required gives a 400,
// else out is left as it is.
std::optional<BodyError> read_text(const nlohmann::json& object, const char* member, std::string_view prefix,
                                   std::size_t min_bytes, std::size_t max_bytes, bool required, std::string& out);

}  // namespace physiod::api
