// The client commands' shared parts (see api_client.h).
#include "daemon/cli/api_client.h"

#include <nlohmann/json.hpp>

#include "api/json_text.h"

namespace physiod::cli {

bool take_api_option(const ParsedOption& o, ApiTarget& into) {
  if (take_token_option(o, into.token)) return true;
  if (o.name != "--url") return false;
  into.url = o.value;
  return true;
}

std::optional<RequestOptions> api_request(const ApiTarget& target, Io& io, std::string_view command, int& exit_code) {
  if (!target.token.database.empty() && !target.token.state_dir.empty()) {
    exit_code = usage_failure(io, command.substr(command.find(' ') + 1), "give --db or --state-dir, not both");
    return std::nullopt;
  }
  const ClientToken token = find_token(target.token);
  if (!token.token) {
    exit_code = report_failure(io, command, "no API token: " + token.message);
    return std::nullopt;
  }
  return RequestOptions{*token.token};
}

Url api_url(const ApiTarget& target, const std::string& path) {
  std::string base = target.url;
  while (!base.empty() && base.back() == '/') base.pop_back();
  return parse_url(base + path);
}

std::string api_error(const HttpReply& reply) {
  // The API's error body: {"error": {"status", "reason", "message"}} (api/http_types.h).
  const nlohmann::json body = nlohmann::json::parse(reply.body, nullptr, false);
  if (body.is_object() && body.contains("error") && body["error"].is_object() && body["error"].contains("message") &&
      body["error"]["message"].is_string())
    return body["error"]["message"].get<std::string>();
  return reply.body;
}

int print_json_reply(Io& io, std::string_view command, const HttpReply& reply, unsigned expected) {
  const nlohmann::json body = nlohmann::json::parse(reply.body, nullptr, false);
  if (reply.status != expected || body.is_discarded())
    return report_failure(io, command, "the daemon answered " + std::to_string(reply.status) + ": " + api_error(reply));
  io.out << api::json_text(body, 2) << '\n';
  return kExitOk;
}

}  // namespace physiod::cli
