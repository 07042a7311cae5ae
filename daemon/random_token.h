// A new API token: random bytes from the kernel, as text.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace physiod::daemon {

// 32 bytes (256 bits: past any guessing, RFC 6750 section 5.2's "cannot be generated,
// modified, or guessed") from getrandom(2), which blocks only until the kernel's pool is
// first initialised at boot.
inline constexpr std::size_t kTokenBytes = 32;

struct RandomToken {
  std::optional<std::string> token;  // kTokenBytes as 2 * kTokenBytes lower-case hex digits
  std::string error;                 // the system's reason, when getrandom failed
};

RandomToken random_token();

}  // namespace physiod::daemon
