// Comparison of secrets whose duration does not depend on where they differ.
#pragma once

#include <string_view>

namespace physiod::api {

// True when `presented` equals `secret`. Every byte of `presented` is compared (no early
// exit at the first difference), so the time taken tells an attacker nothing about how
// much of a guess was right; it depends on the presented length only, which the attacker
// knows anyway.
bool constant_time_equal(std::string_view presented, std::string_view secret);

}  // namespace physiod::api
