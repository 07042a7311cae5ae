// Resolution of the enforced token (see api_token.h).
#include "daemon/api_token.h"

#include "daemon/token_file.h"

namespace physiod::daemon {

ApiToken resolve_api_token(const Config& config, const ApiTokenOptions& options) {
  // Checked by the configuration's table (config.cpp) against api/bearer.h's syntax.
  if (!config.api.token.empty()) return {config.api.token, TokenOrigin::configuration, {}};
  TokenFile f = read_token_file(options.token_file);
  TokenOrigin origin = TokenOrigin::file;
  if (f.status == TokenFileStatus::missing && options.create) {
    f = create_token_file(options.token_file);
    origin = TokenOrigin::created_file;
  }
  if (f.status != TokenFileStatus::ok) return {std::nullopt, origin, f.message};
  return {std::move(f.token), origin, {}};
}

}  // namespace physiod::daemon
