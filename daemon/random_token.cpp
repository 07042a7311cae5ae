// Token generation (see random_token.h).
#include "daemon/random_token.h"

#include <sys/random.h>

#include <array>
#include <cerrno>
#include <cstring>

namespace physiod::daemon {

RandomToken random_token() {
  std::array<unsigned char, kTokenBytes> bytes{};
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = getrandom(bytes.data() + got, bytes.size() - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return {std::nullopt, std::string("getrandom: ") + std::strerror(errno)};
    got += static_cast<std::size_t>(n);
  }
  constexpr char kHex[] = "0123456789abcdef";
  std::string text;
  text.reserve(2 * bytes.size());
  for (unsigned char b : bytes) {
    text.push_back(kHex[b >> 4]);
    text.push_back(kHex[b & 0x0F]);
  }
  return {std::move(text), {}};
}

}  // namespace physiod::daemon
