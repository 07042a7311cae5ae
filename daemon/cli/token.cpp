// physio token: prints the API token physiod enforces and the dashboard URL that carries
// it (the dashboard keeps it and sends it: web/app.js), and with --qr writes that URL as
// a QR code PNG, to print as a sticker for the gateway: in the field nobody logs in to it,
// a phone scans the sticker.
#include "daemon/cli/command.h"
#include "daemon/cli/options.h"
#include "daemon/cli/qr_png.h"
#include "daemon/cli/token_source.h"

namespace physiod::cli {
namespace {

constexpr std::string_view kUsage =
    "[--token T | --config FILE | --db FILE | --state-dir D] [--url http://HOST:PORT] [--qr FILE.png]\n"
    "  Prints the API token, then the dashboard URL with it (URL/?token=TOKEN; --url\n"
    "  defaults to http://127.0.0.1:8080: give the gateway's address as the phones reach\n"
    "  it). --qr FILE.png also writes that URL as a QR code (error correction M, a quiet\n"
    "  zone of 4 modules) to print as a sticker.\n"
    "  The token: --token T; else the configuration's api.token (--config FILE); else the\n"
    "  file 'token' in the state folder: --state-dir D, the folder of --db FILE, of the\n"
    "  configuration's database, or /var/lib/physiod (the installed daemon's; it is mode\n"
    "  0600, owned by the user physiod runs as: run this as root or that user). physio\n"
    "  never makes the file: physiod does, at its first start.";

constexpr std::string_view kDefaultUrl = "http://127.0.0.1:8080";

int run(const Args& args, Io& io) {
  static constexpr OptionSpec kOptions[] = {{"--token"}, {"--config"}, {"--db"}, {"--state-dir"}, {"--url"}, {"--qr"}};
  TokenSourceOptions source;
  std::string url(kDefaultUrl);
  std::string qr_file;
  try {
    for (const ParsedOption& o : parse_options(args, kOptions).options) {
      if (take_token_option(o, source)) continue;
      if (o.name == "--url") url = o.value;
      if (o.name == "--qr") qr_file = o.value;
    }
  } catch (const UsageError& e) {
    return usage_failure(io, "token", e.message);
  }
  if (!source.database.empty() && !source.state_dir.empty())
    return usage_failure(io, "token", "give --db or --state-dir, not both");
  if (!url.starts_with("http://") && !url.starts_with("https://"))
    return usage_failure(io, "token", "--url is http://HOST:PORT or https://HOST:PORT (got '" + url + "')");
  const ClientToken t = find_token(source);
  if (!t.token) return report_failure(io, "physio token", t.message);
  while (url.ends_with('/')) url.pop_back();
  // The token's syntax (api/bearer.h) is URL-safe: it goes in the query as it is.
  const std::string dashboard = url + "/?token=" + *t.token;
  io.out << *t.token << '\n' << dashboard << '\n';
  if (!qr_file.empty()) {
    const QrPngResult r = write_qr_png(dashboard, qr_file);
    if (!r.ok) return report_failure(io, "physio token", r.message);
  }
  return kExitOk;
}

const Registration kReg{{"token", "print the API token and the dashboard URL with it (--qr: as a QR code PNG)", kUsage,
                         run}};

}  // namespace
}  // namespace physiod::cli
