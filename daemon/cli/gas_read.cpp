// physio gas-read: the field tool for a gas analyser's cable and settings, like gpsd's
// gpspipe -w. Opens the serial device through the real driver (drivers/gas/gas_reader.h),
// prints one JSON object per breath ("class":"breath") and per state change, header,
// dropped line or warning ("class":"status"), until interrupted (or --count / --seconds).
// A lost device is retried with backoff, as the daemon does. Exit: 0 on SIGINT/SIGTERM
// or when --count/--seconds is reached, 2 on bad usage (one line on stderr).
#include <iostream>
#include <nlohmann/json.hpp>

#include "api/json_text.h"
#include "daemon/cli/command.h"
#include "daemon/cli/options.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/stop_signal.h"
#include "daemon/gas_json.h"
#include "drivers/gas/gas_reader.h"
#include "drivers/serial/termios_port.h"

namespace physiod::cli {
namespace {

namespace gas = drivers::gas;

constexpr std::string_view kUsage =
    "--device PATH [--baud B] [--format breath-csv] [--columns MAP] [--count N] [--seconds S]\n"
    "       [--no-receive-time]\n"
    "  Prints one JSON object per line: breaths, and status (state, header, dropped, warning).\n"
    "  MAP: field=NAME or field=#N, comma separated (fields t_s, vo2_ml_min, vco2_ml_min,\n"
    "  hr_bpm, rf_bpm, vt_l, ve_l_min, feo2_pct, feco2_pct, rer). --count N: stop after N\n"
    "  breaths; --seconds S: stop after S s; --no-receive-time: leave out the host receive time.\n"
    "  Ends with a \"counters\" status object.";

int usage(Io& io, const std::string& message) { return usage_failure(io, "gas-read", message); }

constexpr OptionSpec kOptions[] = {{"--device"}, {"--baud"},    {"--format"},
                                   {"--columns"}, {"--count"}, {"--seconds"}, {"--no-receive-time", false}};

int run(const Args& args, Io& io) {
  gas::GasReaderOptions o;
  long count = -1;
  double seconds = -1.0;
  bool receive_time = true;
  try {
    for (const ParsedOption& opt : parse_options(args, kOptions).options) {
      if (opt.name == "--no-receive-time") {
        receive_time = false;
      } else if (opt.name == "--device") {
        o.port.path = opt.value;
      } else if (opt.name == "--baud") {
        const auto b = to_int(opt.value);
        if (!b || !drivers::serial::is_standard_baud(*b)) bad_value(opt, "a standard baud rate: 9600, 19200, ..., 115200");
        o.port.baud = *b;
      } else if (opt.name == "--format") {
        o.protocol = opt.value;
      } else if (opt.name == "--columns") {
        o.protocol_options.column_map = opt.value;
      } else if (opt.name == "--count") {
        const auto n = to_int(opt.value);
        if (!n || *n < 1) bad_value(opt, "a number of breaths >= 1");
        count = *n;
      } else if (opt.name == "--seconds") {
        const double v = number_value(opt, "seconds > 0");
        if (!(v > 0)) bad_value(opt, "seconds > 0");
        seconds = v;
      }
    }
  } catch (const UsageError& e) {
    return usage(io, e.message);
  }
  if (o.port.path.empty()) return usage(io, "--device PATH is required");
  gas::GasReaderCreated created = gas::GasReader::create(o, drivers::serial::open_termios_port);
  if (!created.reader) return usage(io, created.message);
  gas::GasReader& reader = *created.reader;

  install_stop_handlers();
  const auto start = std::chrono::steady_clock::now();
  long breaths = 0;
  while (!stop_requested() && (count < 0 || breaths < count)) {
    if (seconds > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= seconds)
      break;
    for (const gas::GasEvent& e : reader.poll(std::chrono::milliseconds(100))) {
      io.out << api::json_text(daemon::gas_event_json(e, receive_time)) << '\n';
      if (e.kind == gas::GasEvent::Kind::breath) ++breaths;
    }
    io.out.flush();
  }
  io.out << api::json_text(daemon::gas_counters_json(reader.counters(), reader.state())) << '\n';
  io.out.flush();
  return kExitOk;
}

const Registration kReg{{"gas-read", "read a gas analyser on a serial port and print its breaths as JSON", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
