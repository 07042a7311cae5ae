// physio export: one export of a running physiod's REST API into a file, streamed as it
// arrives (a session's raw IMU is hundreds of MB) and all or nothing (daemon/cli/
// text_file.h: a failed download, a refused request or a full disk leaves the file as it
// was). What: a session's breaths.csv (the session CSV that physio fit reads), session.csv
// (the 1-s grid the identification used), events, imu (CSV or NDJSON), models, or one
// output's model (vo2, vco2: the fitted-model JSON that physio predict --model reads);
// or everything stored about one athlete. A running session's export is what is stored so
// far. Says on stderr how many bytes it wrote where.
#include <array>
#include <cstdint>
#include <ostream>
#include <optional>
#include <string>

#include "daemon/cli/api_client.h"
#include "daemon/cli/command.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/options.h"
#include "daemon/cli/text_file.h"

namespace physiod::cli {
namespace {

constexpr std::string_view kName = "physio export";

const std::string kUsage =
    "--session ID --what breaths|session|events|imu|models|vo2|vco2 [--format csv|ndjson] --out FILE\n"
    "       [--url http://HOST:PORT] [TOKEN OPTIONS]\n"
    "       physio export --athlete ID --out FILE [--url ...] [TOKEN OPTIONS]\n"
    "  --session: one export of the session (GET /api/v1/sessions/ID/...): breaths.csv,\n"
    "  session.csv, events, imu (--format csv, the default, or ndjson), models, models/vo2,\n"
    "  models/vco2. --athlete: everything stored about the athlete (GET\n"
    "  /api/v1/athletes/ID/export). FILE '-' is stdout; a file is replaced whole or not at all.\n" +
    std::string(kApiOptionsUsage);

struct What {
  std::string_view name;
  std::string_view path;  // after /api/v1/sessions/ID/
};
constexpr std::array<What, 7> kWhats = {{{"breaths", "breaths.csv"},
                                          {"session", "session.csv"},
                                          {"events", "events"},
                                          {"imu", "imu"},
                                          {"models", "models"},
                                          {"vo2", "models/vo2"},
                                          {"vco2", "models/vco2"}}};

constexpr int kExportTimeout_s = 60;

int usage(Io& io, const std::string& m) { return usage_failure(io, "export", m); }

bool positive_id(const std::string& s) { return to_int(s) && *to_int(s) > 0; }

int run(const Args& args, Io& io) {
  static constexpr OptionSpec kOptions[] = {{"--session"}, {"--athlete"}, {"--what"},   {"--format"},
                                            {"--out"},     {"--url"},     {"--token"},  {"--config"},
                                            {"--db"},      {"--state-dir"}};
  ApiTarget target;
  std::string session, athlete, what, format, out;
  try {
    for (const ParsedOption& o : parse_options(args, kOptions).options) {
      if (take_api_option(o, target)) continue;
      (o.name == "--session" ? session : o.name == "--athlete" ? athlete : o.name == "--what" ? what
                                                                  : o.name == "--format" ? format
                                                                                         : out) = o.value;
    }
  } catch (const UsageError& e) {
    return usage(io, e.message);
  }
  if (session.empty() == athlete.empty()) return usage(io, "give --session ID or --athlete ID (one of them)");
  if (out.empty()) return usage(io, "--out FILE is needed ('-' for stdout)");
  std::string path;
  if (!athlete.empty()) {
    if (!positive_id(athlete)) return usage(io, "the athlete ID is a positive integer (got '" + athlete + "')");
    if (!what.empty() || !format.empty()) return usage(io, "--what and --format are for --session");
    path = "/api/v1/athletes/" + athlete + "/export";
  } else {
    if (!positive_id(session)) return usage(io, "the session ID is a positive integer (got '" + session + "')");
    const What* w = nullptr;
    for (const What& candidate : kWhats)
      if (candidate.name == what) w = &candidate;
    if (!w) return usage(io, "--what takes breaths, session, events, imu, models, vo2 or vco2 (got '" + what + "')");
    if (!format.empty() && w->name != "imu") return usage(io, "--format is for --what imu");
    if (!format.empty() && format != "csv" && format != "ndjson")
      return usage(io, "--format takes csv or ndjson (got '" + format + "')");
    path = "/api/v1/sessions/" + session + "/" + std::string(w->path) + (format.empty() ? "" : "?format=" + format);
  }
  int exit_code = kExitOk;
  const std::optional<RequestOptions> request = api_request(target, io, kName, exit_code);
  if (!request) return exit_code;

  std::string error;
  std::optional<OutputFile> file = OutputFile::open(out, io.out, error);
  if (!file) return report_failure(io, kName, error);
  std::uint64_t bytes = 0;
  try {
    RequestOptions options = *request;
    // The daemon answers at once and streams what it reads from its store; a stall this
    // long is a dead connection, not a slow export.
    options.timeout_s = kExportTimeout_s;
    const HttpReply reply = http_download(api_url(target, path), options, [&](std::string_view piece) {
      bytes += piece.size();
      return file->write(piece, error);
    });
    if (!error.empty()) return report_failure(io, kName, error);
    if (reply.status != 200)
      return report_failure(io, kName, "the daemon answered " + std::to_string(reply.status) + ": " + api_error(reply));
  } catch (const std::exception& e) {
    return report_failure(io, kName, error.empty() ? std::string(e.what()) : error);
  }
  if (!file->commit(error)) return report_failure(io, kName, error);
  if (out != "-") io.err << "physio export: " << bytes << " bytes written to " << out << '\n';
  return kExitOk;
}

const Registration kReg{{"export", "download a session's data or models, or an athlete's records, into a file", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
