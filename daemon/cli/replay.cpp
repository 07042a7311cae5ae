// physio replay: runs a stored session through the session's stages again from its raw
// IMU and breaths (daemon/session/replay.h) and compares the recomputed phases, strides,
// cues and live model snapshots with the stored ones. Exit 0 when they are identical (or, for a session that
// did not stop, when the stored rows are the replay's first ones), 1 when a row differs
// (the first such row is printed, stored and recomputed) or the session cannot be read.
#include <filesystem>
#include <iostream>
#include <sstream>

#include "api/json_text.h"
#include "daemon/cli/command.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/options.h"
#include "daemon/cli/text_file.h"
#include "daemon/log.h"
#include "daemon/session/replay.h"

namespace physiod::cli {
namespace {

constexpr std::string_view kUsage =
    "--db FILE --session ID [--json OUT] [--csv OUT] [--verbose]\n"
    "  Replays session ID of the physiod database FILE (read, never written) and compares\n"
    "  what the stages compute with what the session stored. --json writes the recomputed\n"
    "  rows as one JSON object per line ({\"t_s\",\"class\",\"payload\"}). --csv writes the\n"
    "  session's identification grid as a session CSV (phase and the two outputs, per kg when\n"
    "  the mass is known), from which `physio fit` gives the stored whole-session models.\n"
    "  --verbose shows the stages' log on stderr.";

int usage(Io& io, const std::string& m) { return usage_failure(io, "replay", m); }

std::string ndjson(const std::vector<daemon::session::EventRow>& rows) {
  std::string out;
  for (const auto& r : rows) {
    nlohmann::ordered_json line{{"t_s", r.t_s}, {"class", r.event_class}};
    line["payload"] = nlohmann::json::parse(r.payload_json, nullptr, false);
    out += api::json_text(line) + "\n";
  }
  return out;
}

int run(const Args& args, Io& io) {
  static constexpr OptionSpec kOptions[] = {{"--db"}, {"--session"}, {"--json"}, {"--csv"}, {"--verbose", false}};
  std::string db_path, json_path, csv_path;
  std::optional<int> session_id;
  bool verbose = false;
  try {
    for (const ParsedOption& o : parse_options(args, kOptions).options) {
      if (o.name == "--db") db_path = o.value;
      if (o.name == "--json") json_path = o.value;
      if (o.name == "--csv") csv_path = o.value;
      if (o.name == "--verbose") verbose = true;
      if (o.name == "--session") {
        session_id = to_int(o.value);
        if (!session_id || *session_id <= 0)
          return usage(io, "--session takes a positive integer (got '" + o.value + "')");
      }
    }
  } catch (const UsageError& e) {
    return usage(io, e.message);
  }
  if (db_path.empty() || !session_id) return usage(io, "--db and --session are needed");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(db_path, ec))
    return report_failure(io, "physio replay", "no database file " + db_path);
  std::ostringstream quiet;
  daemon::Logger log(verbose ? io.err : quiet, daemon::LogLevel::info);
  daemon::session::ReplayResult r;
  try {
    // No integrity check (a replay reads what it needs and says so if it cannot).
    const db::Database database = db::Database::open(db_path, db::OpenOptions{db::CheckKind::none});
    r = daemon::session::replay_session(database, *session_id, log);
  } catch (const std::exception& e) {
    return report_failure(io, "physio replay", db_path + ": " + e.what());
  }
  if (r.status == daemon::session::ReplayStatus::failed) return report_failure(io, "physio replay", r.message);
  if (!json_path.empty()) {
    std::string error;
    if (!write_file_atomically(json_path, ndjson(r.replayed), io.err, error))
      return report_failure(io, "physio replay", error);
  }
  if (!csv_path.empty()) {
    if (r.grid_csv.empty())
      return report_failure(io, "physio replay", r.message + "; no identification grid (the session did not stop, or had no breath)");
    std::string error;
    if (!write_file_atomically(csv_path, r.grid_csv, io.err, error)) return report_failure(io, "physio replay", error);
  }
  io.out << r.message << '\n';
  if (r.status != daemon::session::ReplayStatus::different) return kExitOk;
  const std::size_t i = *r.first_difference;
  const auto show = [&](const char* what, const std::vector<daemon::session::EventRow>& rows) {
    io.out << "  " << what << " row " << i << ": ";
    if (i < rows.size())
      io.out << rows[i].event_class << " at " << rows[i].t_s << " s " << rows[i].payload_json << '\n';
    else
      io.out << "(none)\n";
  };
  show("stored", r.stored);
  show("replayed", r.replayed);
  return kExitFailure;
}

const Registration kReg{{"replay", "run a stored session through the stages again and compare", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
