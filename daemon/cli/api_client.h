// What physio's client commands (session, sessions, athletes, export) share: the
// daemon's address and API token from the command line, and the API's answers read back
// (a JSON body printed, or the API's error message as the command's one failure line).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "daemon/cli/command.h"
#include "daemon/cli/http_client.h"
#include "daemon/cli/options.h"
#include "daemon/cli/token_source.h"

namespace physiod::cli {

inline constexpr std::string_view kDefaultUrl = "http://127.0.0.1:8080";

// The usage lines of the options below, for each command's usage text.
inline constexpr std::string_view kApiOptionsUsage =
    "  --url defaults to http://127.0.0.1:8080.\n"
    "  TOKEN OPTIONS: the API token, as physio token finds it: --token T, --config FILE,\n"
    "  --db FILE or --state-dir D (default /var/lib/physiod/token; physio help token).";

struct ApiTarget {
  std::string url{kDefaultUrl};  // the daemon's base URL
  TokenSourceOptions token;
};

// True when `o` is --url or a token option (then stored in `into`).
bool take_api_option(const ParsedOption& o, ApiTarget& into);

// The request options (the token) for `target`, or nullopt after the failure line
// (`command` as users type it: "physio export") with `exit_code` set.
std::optional<RequestOptions> api_request(const ApiTarget& target, Io& io, std::string_view command, int& exit_code);

// The URL of `path` ("/api/v1/...") on the target's daemon.
Url api_url(const ApiTarget& target, const std::string& path);

// The API's error message of a reply (its {"error": {"message"}}), else the body as it is.
std::string api_error(const HttpReply& reply);

// `reply`'s JSON body pretty-printed on stdout when its status is `expected`; otherwise
// "COMMAND: the daemon answered STATUS: MESSAGE" and exit 1.
int print_json_reply(Io& io, std::string_view command, const HttpReply& reply, unsigned expected);

}  // namespace physiod::cli
