// JSON forms of the api's value types (the wire format of the REST API).
#pragma once

#include <nlohmann/json.hpp>

#include "api/backend.h"

namespace physiod::api {

nlohmann::json to_json(const HealthReport& h);

}  // namespace physiod::api
