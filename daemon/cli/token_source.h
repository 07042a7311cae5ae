// How physio's daemon commands find the API token (physio token, session, health): the
// same options for each, resolved as physiod resolves it (daemon/api_token.h), except
// that physio never creates a token file.
#pragma once

#include <optional>
#include <string>

#include "daemon/cli/options.h"

namespace physiod::cli {

struct TokenSourceOptions {
  std::string token;      // --token T: this token, nothing read
  std::string config;     // --config FILE: physiod's configuration (its api.token, its database's folder)
  std::string database;   // --db FILE: the state folder is FILE's folder
  std::string state_dir;  // --state-dir D: the state folder is D
};

// True when `o` is --token, --config, --db or --state-dir (then stored in `into`).
bool take_token_option(const ParsedOption& o, TokenSourceOptions& into);

struct ClientToken {
  std::optional<std::string> token;
  std::string where;    // where it came from, for messages: "--token", "api.token of FILE", "FILE"
  std::string message;  // no token: why (the file missing or refused, with the fix)
};

ClientToken find_token(const TokenSourceOptions& options);

}  // namespace physiod::cli
