// Constant-time comparison (see constant_time.h).
#include "api/constant_time.h"

#include <cstddef>

namespace physiod::api {

bool constant_time_equal(std::string_view presented, std::string_view secret) {
  // A length difference is folded into the accumulator rather than returned at once.
  std::size_t diff = presented.size() ^ secret.size();
  if (secret.empty()) return false;  // no secret: nothing may match (and no index below)
  for (std::size_t i = 0; i < presented.size(); ++i)
    diff |= static_cast<unsigned char>(presented[i]) ^ static_cast<unsigned char>(secret[i % secret.size()]);
  return diff == 0;
}

}  // namespace physiod::api
