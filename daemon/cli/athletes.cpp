// physio athletes: the athletes a running physiod stores, over its REST API
// (GET /api/v1/athletes, GET /api/v1/athletes/{id}). Prints their JSON; exit 1 with the
// daemon's reason (no such athlete). Creating, editing and erasing them are the REST API's
// (and the dashboard's); everything stored about one is `physio export --athlete ID`.
#include "daemon/cli/api_client.h"
#include "daemon/cli/command.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/options.h"

namespace physiod::cli {
namespace {

constexpr std::string_view kName = "physio athletes";

const std::string kUsage =
    "[ID] [--url http://HOST:PORT] [TOKEN OPTIONS]\n"
    "  Every stored athlete as JSON, or athlete ID alone.\n" +
    std::string(kApiOptionsUsage);

int run(const Args& args, Io& io) {
  static constexpr OptionSpec kOptions[] = {{"--url"}, {"--token"}, {"--config"}, {"--db"}, {"--state-dir"}};
  ApiTarget target;
  std::string path = "/api/v1/athletes";
  try {
    const ParsedArgs p = parse_options(args, kOptions, 1);
    for (const ParsedOption& o : p.options) take_api_option(o, target);
    if (!p.positional.empty()) {
      const std::optional<int> id = to_int(p.positional.front());
      if (!id || *id <= 0)
        return usage_failure(io, "athletes", "the athlete ID is a positive integer (got '" + p.positional.front() + "')");
      path += "/" + p.positional.front();
    }
  } catch (const UsageError& e) {
    return usage_failure(io, "athletes", e.message);
  }
  int exit_code = kExitOk;
  const std::optional<RequestOptions> request = api_request(target, io, kName, exit_code);
  if (!request) return exit_code;
  try {
    return print_json_reply(io, kName, http_get(api_url(target, path), *request), 200);
  } catch (const std::exception& e) {
    return report_failure(io, kName, e.what());
  }
}

const Registration kReg{{"athletes", "list the athletes a running physiod stores, or show one", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
