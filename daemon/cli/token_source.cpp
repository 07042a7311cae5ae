// Finding the API token for physio (see token_source.h).
#include "daemon/cli/token_source.h"

#include "api/bearer.h"
#include "daemon/api_token.h"
#include "daemon/config.h"
#include "daemon/state_paths.h"
#include "daemon/token_file.h"

namespace physiod::cli {
namespace fs = std::filesystem;

bool take_token_option(const ParsedOption& o, TokenSourceOptions& into) {
  std::string* field = o.name == "--token"       ? &into.token
                       : o.name == "--config"    ? &into.config
                       : o.name == "--db"        ? &into.database
                       : o.name == "--state-dir" ? &into.state_dir
                                                 : nullptr;
  if (!field) return false;
  *field = o.value;
  return true;
}

ClientToken find_token(const TokenSourceOptions& options) {
  if (!options.token.empty()) {
    if (const std::string e = api::token_syntax_error(options.token); !e.empty())
      return {std::nullopt, "--token", "--token: " + e};
    return {options.token, "--token", {}};
  }
  daemon::Config config;
  if (!options.config.empty()) {
    daemon::ConfigResult loaded = daemon::load_config(options.config);
    if (!loaded.config) return {std::nullopt, options.config, loaded.error};
    config = *loaded.config;
  }
  fs::path file;
  if (!options.state_dir.empty())
    file = fs::path(options.state_dir) / daemon::kTokenFileName;
  else if (!options.database.empty())
    file = daemon::token_path_for_database(options.database);
  else if (!config.database.empty())
    file = daemon::token_path_for_database(config.database);
  else
    file = fs::path(daemon::kInstalledStateFolder) / daemon::kTokenFileName;
  daemon::ApiToken t = daemon::resolve_api_token(config, {file, false});
  const std::string where =
      t.origin == daemon::TokenOrigin::configuration ? "api.token of " + options.config : file.string();
  if (!t.token) {
    const bool missing = daemon::read_token_file(file).status == daemon::TokenFileStatus::missing;
    return {std::nullopt, where,
            t.message + (missing ? " (physiod makes it at its first start; give --db, --state-dir or --token)" : "")};
  }
  return {std::move(t.token), where, {}};
}

}  // namespace physiod::cli
