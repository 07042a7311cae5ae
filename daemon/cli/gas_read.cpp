// physio gas-read: the field tool for a gas analyser's cable and settings, like gpsd's
// gpspipe -w. Opens the serial device through the real driver (drivers/gas/gas_reader.h),
// prints one JSON object per breath ("class":"breath") and per state change, header,
// dropped line or warning ("class":"status"), until interrupted (or --count / --seconds).
// A lost device is retried with backoff, as the daemon does. Exit: 0 on SIGINT/SIGTERM
// or when --count/--seconds is reached, 2 on bad usage (one line on stderr).
#include <iostream>
#include <nlohmann/json.hpp>

#include "daemon/cli/command.h"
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

int usage(Io& io, const std::string& message) {
  io.err << "physio gas-read: " << message << " (usage: physio help gas-read)\n";
  return kExitUsage;
}

int run(const Args& args, Io& io) {
  gas::GasReaderOptions o;
  long count = -1;
  double seconds = -1.0;
  bool receive_time = true;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    if (a == "--no-receive-time") {
      receive_time = false;
    } else if (!has_value && (a == "--device" || a == "--baud" || a == "--format" || a == "--columns" ||
                              a == "--count" || a == "--seconds")) {
      return usage(io, a + " needs a value");
    } else if (a == "--device") {
      o.port.path = args[++i];
    } else if (a == "--baud") {
      const auto b = to_int(args[++i]);
      if (!b || !drivers::serial::is_standard_baud(*b)) return usage(io, "bad baud rate '" + args[i] + "'");
      o.port.baud = *b;
    } else if (a == "--format") {
      o.protocol = args[++i];
    } else if (a == "--columns") {
      o.protocol_options.column_map = args[++i];
    } else if (a == "--count") {
      const auto n = to_int(args[++i]);
      if (!n || *n < 1) return usage(io, "bad --count '" + args[i] + "'");
      count = *n;
    } else if (a == "--seconds") {
      const auto s = to_double(args[++i]);
      if (!s || *s <= 0) return usage(io, "bad --seconds '" + args[i] + "'");
      seconds = *s;
    } else {
      return usage(io, "unexpected argument '" + a + "'");
    }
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
      io.out << daemon::gas_event_json(e, receive_time).dump() << '\n';
      if (e.kind == gas::GasEvent::Kind::breath) ++breaths;
    }
    io.out.flush();
  }
  io.out << daemon::gas_counters_json(reader.counters(), reader.state()).dump() << '\n';
  io.out.flush();
  return kExitOk;
}

const Registration kReg{{"gas-read", "read a gas analyser on a serial port and print its breaths as JSON", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
