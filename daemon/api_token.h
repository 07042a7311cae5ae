// The API token physiod enforces: the configuration's `api.token` when it names one,
// else the state folder's token file, made at the first start. Used at start-up, on
// SIGHUP (a new file or key applies at once), and by physio (which never creates one).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "daemon/config.h"

namespace physiod::daemon {

enum class TokenOrigin { configuration, file, created_file };

struct ApiToken {
  std::optional<std::string> token;  // nullopt: refused or missing (message says why)
  TokenOrigin origin = TokenOrigin::file;
  std::string message;
};

struct ApiTokenOptions {
  std::filesystem::path token_file;  // state_paths.h
  bool create = false;               // make the file with a new token when it is missing
};

ApiToken resolve_api_token(const Config& config, const ApiTokenOptions& options);

}  // namespace physiod::daemon
