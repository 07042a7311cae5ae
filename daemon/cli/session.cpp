// physio session: start, stop and query a stair session on a running physiod, over its
// REST API (POST /api/v1/sessions, POST /api/v1/sessions/{id}/stop,
// GET /api/v1/sessions/{id}, GET /api/v1/sessions). Prints the session's JSON; exit 1 with the daemon's reason
// when it refuses (a session already running, no such session, a bad athlete). Every
// route it uses needs the API token (api/access.h), found as `physio token` finds it.
#include <chrono>
#include <nlohmann/json.hpp>

#include "api/json_text.h"
#include "api/target.h"
#include "daemon/cli/command.h"
#include "daemon/cli/http_client.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/options.h"
#include "daemon/cli/token_source.h"
#include "model/text/utc_time.h"

namespace physiod::cli {
namespace {

constexpr std::string_view kUsage =
    "start --name NAME (--age Y | --hr-max BPM) [--mass-kg M] [--client-utc TIME] [--url http://HOST:PORT]\n"
    "       [TOKEN OPTIONS]\n"
    "       physio session stop ID [--url ...] [TOKEN OPTIONS]\n"
    "       physio session status ID [--url ...] [TOKEN OPTIONS]\n"
    "       physio session list [--athlete NAME] [--from TIME] [--to TIME] [--limit N] [--before ID]\n"
    "       [--url ...] [TOKEN OPTIONS]\n"
    "  start: a session for the athlete (HRmax measured with --hr-max, else from --age by\n"
    "  seed eq. 5.1); one at a time. It sends this machine's clock (or --client-utc, RFC 3339),\n"
    "  which physiod takes for the session's UTC when its own clock is not synchronised.\n"
    "  stop: ends session ID. status: what the store holds. list: the stored sessions, newest\n"
    "  first, a page of --limit (default 20, at most 100) below --before (the next_before of\n"
    "  the page before); --athlete the name exactly, started in [--from, --to) (RFC 3339).\n"
    "  Prints the session as JSON. --url defaults to http://127.0.0.1:8080.\n"
    "  TOKEN OPTIONS: the API token, as physio token finds it: --token T, --config FILE,\n"
    "  --db FILE or --state-dir D (default /var/lib/physiod/token; physio help token).";

int usage(Io& io, const std::string& m) { return usage_failure(io, "session", m); }

int reply_of(Io& io, const HttpReply& r, unsigned expected) {
  const nlohmann::json body = nlohmann::json::parse(r.body, nullptr, false);
  if (r.status != expected || body.is_discarded()) {
    // The API's error body: {"error": {"status", "reason", "message"}} (api/http_types.h).
    const nlohmann::json* message = nullptr;
    if (!body.is_discarded() && body.contains("error") && body["error"].contains("message"))
      message = &body["error"]["message"];
    const std::string why = message && message->is_string() ? message->get<std::string>() : r.body;
    return report_failure(io, "physio session", "the daemon answered " + std::to_string(r.status) + ": " + why);
  }
  io.out << api::json_text(body, 2) << '\n';
  return kExitOk;
}

int run(const Args& args, Io& io) {
  if (args.empty()) return usage(io, "a subcommand is needed: start, stop, status or list");
  const std::string verb = args.front();
  const Args rest(args.begin() + 1, args.end());
  static constexpr OptionSpec kStart[] = {{"--name"},  {"--age"},    {"--hr-max"}, {"--mass-kg"},   {"--url"},
                                          {"--token"}, {"--config"}, {"--db"},     {"--state-dir"}, {"--client-utc"}};
  static constexpr OptionSpec kOther[] = {{"--url"}, {"--token"}, {"--config"}, {"--db"}, {"--state-dir"}};
  static constexpr OptionSpec kList[] = {{"--athlete"}, {"--from"},   {"--to"}, {"--limit"},    {"--before"},
                                         {"--url"},     {"--token"}, {"--config"}, {"--db"}, {"--state-dir"}};
  std::string list_query;  // list: the query, each value percent-encoded (the daemon checks them)
  TokenSourceOptions source;
  std::string url = "http://127.0.0.1:8080";
  nlohmann::json athlete = nlohmann::json::object();
  // This machine's clock, which physiod takes for the session's UTC when its own is not
  // synchronised (a gateway without a real-time clock); --client-utc gives another.
  std::string client_utc = text::utc_text(std::chrono::system_clock::now());
  std::string id;
  try {
    if (verb == "start") {
      for (const ParsedOption& o : parse_options(rest, kStart).options) {
        if (take_token_option(o, source)) continue;
        if (o.name == "--url") {
          url = o.value;
        } else if (o.name == "--name") {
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
      for (const ParsedOption& o : p.options)
        if (!take_token_option(o, source)) url = o.value;
      if (p.positional.empty()) return usage(io, verb + " needs the session ID");
      id = p.positional.front();
      if (!to_int(id) || *to_int(id) <= 0) return usage(io, "the session ID is a positive integer (got '" + id + "')");
    } else if (verb == "list") {
      for (const ParsedOption& o : parse_options(rest, kList).options) {
        if (take_token_option(o, source)) continue;
        if (o.name == "--url") {
          url = o.value;
          continue;
        }
        list_query += (list_query.empty() ? "?" : "&") + std::string(o.name.substr(2)) + "=" + api::percent_encode(o.value);
      }
    } else {
      return usage(io, "unknown subcommand '" + verb + "' (start, stop, status or list)");
    }
  } catch (const UsageError& e) {
    return usage(io, e.message);
  }
  if (!source.database.empty() && !source.state_dir.empty()) return usage(io, "give --db or --state-dir, not both");
  const ClientToken token = find_token(source);
  if (!token.token) return report_failure(io, "physio session", "no API token: " + token.message);
  const RequestOptions request{*token.token};
  while (!url.empty() && url.back() == '/') url.pop_back();
  try {
    if (verb == "start")
      return reply_of(io,
                      http_post(parse_url(url + "/api/v1/sessions"),
                                api::json_text(nlohmann::json{{"athlete", athlete}, {"client_utc", client_utc}}), request),
                      201);
    if (verb == "stop")
      return reply_of(io, http_post(parse_url(url + "/api/v1/sessions/" + id + "/stop"), "", request), 200);
    if (verb == "list") return reply_of(io, http_get(parse_url(url + "/api/v1/sessions" + list_query), request), 200);
    return reply_of(io, http_get(parse_url(url + "/api/v1/sessions/" + id), request), 200);
  } catch (const std::exception& e) {
    return report_failure(io, "physio session", e.what());
  }
}

const Registration kReg{{"session", "start, stop, query or list stair sessions on a running physiod", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
