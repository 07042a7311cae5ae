// physio import: a gas analyser's breath-by-breath export (COSMED or CORTEX; xlsx, or the
// sheet saved as CSV/TSV) -> the session CSV of DESIGN.md, one row per breath:
// t, vo2_ml_min, vco2_ml_min, hr_bpm, rf_bpm, vt_l, ve_l_min (those the export has) and,
// with --mass-kg, vo2_ml_min_kg and vco2_ml_min_kg. The file is read by daemon/import/,
// the table by model/signal/analyser_table.h (layouts, units, times, HR 0 = no signal,
// breaths sharing a time merged). The output file is written to a temporary file in its
// folder and renamed into place, so a failed import leaves no file (and an existing one
// untouched). Exit codes: 0 imported, 1 bad data or an unwritable output, 2 bad usage;
// every failure is one line on stderr, a success one summary line.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "daemon/cli/command.h"
#include "daemon/cli/options.h"
#include "daemon/cli/text_file.h"
#include "daemon/import/analyser_export.h"
#include "model/signal/analyser_table.h"
#include "model/signal/session_csv.h"
#include "model/text/number_format.h"

namespace physiod::cli {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kName = "physio import";
constexpr std::string_view kUsage =
    "FILE [--format cosmed|cortex|auto] [--mass-kg M] -o OUT.csv\n"
    "  FILE: an analyser export, xlsx (its first worksheet) or CSV/TSV text ('-': stdin).\n"
    "  Writes the session CSV to OUT.csv ('-': stdout): one row per breath, t in seconds\n"
    "  (breaths sharing a time: one row, their mean; HR 0 is no heart-rate signal).\n"
    "  --format: the export's layout (default auto: told by the headers).\n"
    "  --mass-kg: body mass; adds vo2_ml_min_kg and vco2_ml_min_kg.";
constexpr double kMaxMassKg = 1000.0;

struct ImportArgs {
  std::string input;
  std::string output;
  signal::AnalyserFormat format = signal::AnalyserFormat::automatic;
  std::optional<double> mass_kg;
};

constexpr OptionSpec kOptions[] = {{"--format"}, {"--mass-kg"}, {"-o"}, {"--out"}};

ImportArgs parse_args(const Args& args) {
  ImportArgs a;
  const ParsedArgs parsed = parse_options(args, kOptions, 1);
  for (const ParsedOption& opt : parsed.options) {
    const std::string& value = opt.value;
    if (opt.name == "--format") {
      const auto f = signal::parse_analyser_format(value);
      if (!f) bad_value(opt, "cosmed|cortex|auto");
      a.format = *f;
    } else if (opt.name == "--mass-kg") {
      constexpr std::string_view kWant = "a body mass in kg, > 0 and < 1000";
      const double m = number_value(opt, kWant);
      if (!(m > 0.0 && m < kMaxMassKg)) bad_value(opt, kWant);
      a.mass_kg = m;
    } else if (opt.name == "-o" || opt.name == "--out") {
      if (value.empty()) throw UsageError{"option " + std::string(opt.name) + " needs a file name"};
      a.output = value;
    }
  }
  if (parsed.positional.empty()) throw UsageError{"FILE is required"};
  a.input = parsed.positional.front();
  if (a.output.empty()) throw UsageError{"-o OUT.csv is required"};
  return a;
}

// h:mm:ss, with milliseconds when the time has them.
std::string clock_text(double t_s) {
  const bool negative = t_s < 0.0;
  const long long ms = std::llround(std::fabs(t_s) * 1000.0);
  char buf[48];
  const long long s = ms / 1000;
  if (ms % 1000 == 0)
    std::snprintf(buf, sizeof buf, "%s%lld:%02lld:%02lld", negative ? "-" : "", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%s%lld:%02lld:%02lld.%03lld", negative ? "-" : "", s / 3600, s / 60 % 60, s % 60,
                  ms % 1000);
  return buf;
}

std::string summary(const ImportArgs& a, const daemon::AnalyserExport& e, const signal::BreathTable& t,
                    const signal::BreathChannels& c) {
  std::string s = std::string(kName) + ": " + a.input + ": " + std::string(signal::format_name(t.format)) +
                  (a.format == signal::AnalyserFormat::automatic ? " (detected)" : "") + ", " + e.source + ", header " +
                  (t.naming == signal::CellNaming::spreadsheet ? "row " : "line ") + std::to_string(t.header_row) +
                  ": " + std::to_string(t.breaths.size()) + " breaths, t " + text::shortest(c.t_first_s) + " s to " +
                  text::shortest(c.t_last_s) + " s (" + clock_text(c.t_first_s) + " to " + clock_text(c.t_last_s) + "); " +
                  std::to_string(c.rows) + " rows of ";
  for (std::size_t k = 0; k < c.channels.size(); ++k) s += (k ? ", " : "") + c.channels[k].name;
  s += " -> " + (a.output == "-" ? std::string("stdout") : a.output);
  for (const std::string& n : c.notes) s += "; note: " + n;
  return s;
}

int data_error(Io& io, const std::string& message) { return report_failure(io, kName, message); }

int run(const Args& args, Io& io) {
  ImportArgs a;
  try {
    a = parse_args(args);
  } catch (const UsageError& e) {
    return usage_failure(io, "import", e.message);
  }

  const daemon::AnalyserExport e = daemon::read_analyser_export(a.input, io.in);
  if (e.status != daemon::ExportStatus::ok) return data_error(io, a.input + ": " + e.message);
  const signal::BreathTable table = signal::read_breath_table(e.grid, {a.format});
  if (table.status != signal::BreathTableStatus::ok)
    return data_error(io, a.input + ": " + e.source + ": " + table.message);
  const signal::BreathChannels channels = signal::breath_channels(table, {a.mass_kg});
  if (channels.status != signal::BreathChannelStatus::ok) return data_error(io, a.input + ": " + channels.message);
  const signal::CsvText csv = signal::format_session_csv(channels.channels);
  if (csv.status != signal::CsvStatus::ok)
    return data_error(io, a.input + ": cannot format the session CSV: " + csv.message);

  std::string error;
  if (!write_file_atomically(a.output, csv.text, io.out, error)) return data_error(io, error);
  io.err << summary(a, e, table, channels) << '\n';
  return kExitOk;
}

const Registration kReg{
    {"import", "convert a gas analyser's export (COSMED, CORTEX; xlsx, CSV, TSV) to a session CSV", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
