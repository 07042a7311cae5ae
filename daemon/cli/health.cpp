// physio health: asks a running physiod for its health and prints it.
#include <iostream>
#include <nlohmann/json.hpp>

#include "api/json_text.h"
#include "daemon/cli/command.h"
#include "daemon/cli/http_client.h"
#include "daemon/cli/options.h"

namespace physiod::cli {
namespace {

int run(const Args& args, Io& io) {
  std::string url = "http://127.0.0.1:8080";
  static constexpr OptionSpec kOptions[] = {{"--url"}};
  try {
    for (const ParsedOption& opt : parse_options(args, kOptions).options) url = opt.value;
  } catch (const UsageError& e) {
    return usage_failure(io, "health", e.message);
  }
  while (!url.empty() && url.back() == '/') url.pop_back();
  Url u = parse_url(url + "/api/v1/health");
  const HttpReply reply = http_get(u);
  const auto body = nlohmann::json::parse(reply.body, nullptr, false);
  if (reply.status != 200 || body.is_discarded()) {
    io.err << "physio health: " << url << " answered " << reply.status << ": " << reply.body << '\n';
    return kExitFailure;
  }
  io.out << api::json_text(body, 2) << '\n';
  return body.value("status", "") == "ok" ? kExitOk : kExitFailure;
}

const Registration kReg{{"health", "query a running physiod's health (exit 1 unless ok)", "[--url http://HOST:PORT]", run}};

}  // namespace
}  // namespace physiod::cli
