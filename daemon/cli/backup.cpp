// physio backup: a consistent copy of a physiod database while physiod runs on it
// (db/backup.h: SQLite's online backup in one read transaction, checked, then renamed into
// place). Exit 0 with a line saying what was copied, 1 when it could not be made.
#include <string>

#include "daemon/cli/command.h"
#include "daemon/cli/options.h"
#include "db/backup.h"

namespace physiod::cli {
namespace {

constexpr std::string_view kUsage =
    "--db FILE OUT\n"
    "  Copies the physiod database FILE to OUT (a new or regular file, replaced whole) while\n"
    "  physiod may be writing it: every row committed before the copy began is in it. The\n"
    "  copy is checked (PRAGMA integrity_check) before it replaces OUT; FILE is not written.";

int run(const Args& args, Io& io) {
  static constexpr OptionSpec kOptions[] = {{"--db"}};
  std::string db_path;
  std::vector<std::string> rest;
  try {
    const ParsedArgs parsed = parse_options(args, kOptions, 1);
    for (const ParsedOption& o : parsed.options) db_path = o.value;
    rest = parsed.positional;
  } catch (const UsageError& e) {
    return usage_failure(io, "backup", e.message);
  }
  if (db_path.empty() || rest.size() != 1) return usage_failure(io, "backup", "--db FILE and one OUT are needed");
  if (rest[0] == "-") return usage_failure(io, "backup", "OUT must be a file (a database cannot go to stdout)");
  const db::BackupSummary s = db::backup_database(db_path, rest[0]);
  if (!s.ok) return report_failure(io, "physio backup", s.message);
  io.out << "physio backup: " << s.message << '\n';
  return kExitOk;
}

}  // namespace

static const Registration kReg{{"backup", "a consistent copy of a physiod database while it runs", kUsage, run}};

}  // namespace physiod::cli
