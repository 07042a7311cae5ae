// The OpenAPI 3.1 document of the REST API (api/openapi.json, written by hand), built into
// the library at configure time (api/CMakeLists.txt), so that a daemon serves the document
// of the routes it was built with at GET /api/v1/openapi.json.
#pragma once

#include <string_view>

namespace physiod::api {

std::string_view openapi_document();

}  // namespace physiod::api
