// physio sessions: the stored sessions of a running physiod, newest first, over its REST
// API (GET /api/v1/sessions: one page, with the cursor of the next). Prints the page's
// JSON; every filter is sent as it is given (percent-encoded) and checked by the daemon.
#include "api/target.h"
#include "daemon/cli/api_client.h"
#include "daemon/cli/command.h"
#include "daemon/cli/options.h"

namespace physiod::cli {
namespace {

constexpr std::string_view kName = "physio sessions";

const std::string kUsage =
    "[--athlete NAME] [--from TIME] [--to TIME] [--limit N] [--before ID] [--url http://HOST:PORT]\n"
    "       [TOKEN OPTIONS]\n"
    "  The stored sessions, newest first: a page of --limit (default 20, at most 100) below\n"
    "  --before (the next_before of the page before); --athlete the name exactly, started in\n"
    "  [--from, --to) (RFC 3339). Prints the page as JSON.\n" +
    std::string(kApiOptionsUsage);

int run(const Args& args, Io& io) {
  static constexpr OptionSpec kOptions[] = {{"--athlete"}, {"--from"},  {"--to"},     {"--limit"}, {"--before"},
                                            {"--url"},     {"--token"}, {"--config"}, {"--db"},    {"--state-dir"}};
  ApiTarget target;
  std::string query;  // each value percent-encoded
  try {
    for (const ParsedOption& o : parse_options(args, kOptions).options) {
      if (take_api_option(o, target)) continue;
      query += (query.empty() ? "?" : "&") + std::string(o.name.substr(2)) + "=" + api::percent_encode(o.value);
    }
  } catch (const UsageError& e) {
    return usage_failure(io, "sessions", e.message);
  }
  int exit_code = kExitOk;
  const std::optional<RequestOptions> request = api_request(target, io, kName, exit_code);
  if (!request) return exit_code;
  try {
    return print_json_reply(io, kName, http_get(api_url(target, "/api/v1/sessions" + query), *request), 200);
  } catch (const std::exception& e) {
    return report_failure(io, kName, e.what());
  }
}

const Registration kReg{{"sessions", "list the stored sessions of a running physiod, newest first", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
