// physio session: start, stop and query a stair session on a running physiod, over its
// REST API (POST /api/v1/sessions, POST /api/v1/sessions/{id}/stop,
// GET /api/v1/sessions/{id}). Prints the session's JSON; exit 1 with the daemon's reason
// when it refuses (a session already running, no such session, a bad athlete). Every
// route it uses needs the API token (api/access.h), found as `physio token` finds it.
// The stored sessions are listed by `physio sessions`.
#include <chrono>
#include <nlohmann/json.hpp>

#include "api/json_text.h"
#include "daemon/cli/api_client.h"
#include "daemon/cli/command.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/options.h"
#include "model/text/utc_time.h"

namespace physiod::cli {
namespace {

constexpr std::string_view kName = "physio session";

const std::string kUsage =
    "start --name NAME (--age Y | --hr-max BPM) [--mass-kg M] [--client-utc TIME] [--url http://HOST:PORT]\n"
    "       [TOKEN OPTIONS]\n"
    "       physio session stop ID [--url ...] [TOKEN OPTIONS]\n"
    "       physio session status ID [--url ...] [TOKEN OPTIONS]\n"
    "  start: a session for the athlete (HRmax measured with --hr-max, else from --age by\n"
    "  seed eq. 5.1); one at a time. It sends this machine's clock (or --client-utc, RFC 3339),\n"
    "  which physiod takes for the session's UTC when its own clock is not synchronised.\n"
    "  stop: ends session ID. status: what the store holds (physio sessions lists them).\n"
    "  Prints the session as JSON.\n" +
    std::string(kApiOptionsUsage);

int usage(Io& io, const std::string& m) { return usage_failure(io, "session", m); }

int run(const Args& args, Io& io) {
  if (args.empty()) return usage(io, "a subcommand is needed: start, stop or status");
  const std::string verb = args.front();
  const Args rest(args.begin() + 1, args.end());
  static constexpr OptionSpec kStart[] = {{"--name"},  {"--age"},    {"--hr-max"}, {"--mass-kg"},   {"--url"},
                                          {"--token"}, {"--config"}, {"--db"},     {"--state-dir"}, {"--client-utc"}};
  static constexpr OptionSpec kOther[] = {{"--url"}, {"--token"}, {"--config"}, {"--db"}, {"--state-dir"}};
  ApiTarget target;
  nlohmann::json athlete = nlohmann::json::object();
  // This machine's clock, which physiod takes for the session's UTC when its own is not
  // synchronised (a gateway without a real-time clock); --client-utc gives another.
  std::string client_utc = text::utc_text(std::chrono::system_clock::now());
  std::string id;
  try {
    if (verb == "start") {
      for (const ParsedOption& o : parse_options(rest, kStart).options) {
        if (take_api_option(o, target)) continue;
        if (o.name == "--name") {
          athlete["name"] = o.value;
        } else if (o.name == "--client-utc") {
          if (!text::parse_utc_text(o.value))
            return usage(io, "--client-utc takes an RFC 3339 time such as 2026-12-18T09:30:00Z (got '" + o.value + "')");
          client_utc = o.value;
        } else {
          const std::optional<double> v = to_double(o.value);
          if (!v) return usage(io, "option " + std::string(o.name) + " takes a number (got '" + o.value + "')");
          athlete[o.name == "--age" ? "age_years" : o.name == "--hr-max" ? "hr_max_bpm" : "mass_kg"] = *v;
        }
      }
      if (!athlete.contains("name")) return usage(io, "start needs --name");
    } else if (verb == "stop" || verb == "status") {
      const ParsedArgs p = parse_options(rest, kOther, 1);
      for (const ParsedOption& o : p.options) take_api_option(o, target);
      if (p.positional.empty()) return usage(io, verb + " needs the session ID");
      id = p.positional.front();
      if (!to_int(id) || *to_int(id) <= 0) return usage(io, "the session ID is a positive integer (got '" + id + "')");
    } else {
      return usage(io, "unknown subcommand '" + verb + "' (start, stop or status; physio sessions lists them)");
    }
  } catch (const UsageError& e) {
    return usage(io, e.message);
  }
  int exit_code = kExitOk;
  const std::optional<RequestOptions> request = api_request(target, io, kName, exit_code);
  if (!request) return exit_code;
  try {
    if (verb == "start")
      return print_json_reply(
          io, kName,
          http_post(api_url(target, "/api/v1/sessions"),
                    api::json_text(nlohmann::json{{"athlete", athlete}, {"client_utc", client_utc}}), *request),
          201);
    if (verb == "stop")
      return print_json_reply(io, kName, http_post(api_url(target, "/api/v1/sessions/" + id + "/stop"), "", *request),
                              200);
    return print_json_reply(io, kName, http_get(api_url(target, "/api/v1/sessions/" + id), *request), 200);
  } catch (const std::exception& e) {
    return report_failure(io, kName, e.what());
  }
}

const Registration kReg{{"session", "start, stop or query a stair session on a running physiod", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
