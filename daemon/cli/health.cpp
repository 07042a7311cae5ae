// physio health: asks a running physiod for its health and prints it. Health is open from
// loopback (api/access.h); from elsewhere it needs the token, which is sent when one of
// the token options is given.
#include <iostream>
#include <nlohmann/json.hpp>

#include "api/json_text.h"
#include "daemon/cli/command.h"
#include "daemon/cli/http_client.h"
#include "daemon/cli/options.h"
#include "daemon/cli/token_source.h"

namespace physiod::cli {
namespace {

int run(const Args& args, Io& io) {
  std::string url = "http://127.0.0.1:8080";
  static constexpr OptionSpec kOptions[] = {{"--url"}, {"--token"}, {"--config"}, {"--db"}, {"--state-dir"}};
  TokenSourceOptions source;
  bool token_asked = false;
  try {
    for (const ParsedOption& opt : parse_options(args, kOptions).options) {
      if (take_token_option(opt, source)) {
        token_asked = true;
        continue;
      }
      url = opt.value;
    }
  } catch (const UsageError& e) {
    return usage_failure(io, "health", e.message);
  }
  if (!source.database.empty() && !source.state_dir.empty())
    return usage_failure(io, "health", "give --db or --state-dir, not both");
  RequestOptions request;
  if (token_asked) {
    const ClientToken token = find_token(source);
    if (!token.token) return report_failure(io, "physio health", "no API token: " + token.message);
    request.token = *token.token;
  }
  while (!url.empty() && url.back() == '/') url.pop_back();
  Url u = parse_url(url + "/api/v1/health");
  const HttpReply reply = http_get(u, request);
  const auto body = nlohmann::json::parse(reply.body, nullptr, false);
  if (reply.status != 200 || body.is_discarded()) {
    io.err << "physio health: " << url << " answered " << reply.status << ": " << reply.body << '\n';
    return kExitFailure;
  }
  io.out << api::json_text(body, 2) << '\n';
  return body.value("status", "") == "ok" ? kExitOk : kExitFailure;
}

const Registration kReg{{"health", "query a running physiod's health (exit 1 unless ok)", "[--url http://HOST:PORT] [--token T | --config FILE | --db FILE | --state-dir D]\n"
                         "  Health is open from the gateway itself (loopback); from elsewhere give the\n"
                         "  API token as physio token finds it (physio help token).",
                         run}};

}  // namespace
}  // namespace physiod::cli
