// physio simulate gas: a breath-by-breath gas analyser on a pseudo-terminal, for field
// rehearsal and tests (daemon/simulated_analyser.h): a virtual athlete follows an
// exercise-phase schedule or live commands on stdin, and its breaths go out in the
// "breath-csv" protocol, so that `physio gas-read` or physiod read them through the real
// termios driver.
//
// stdout: the pty's path on the first line, and again after each reconnect. stdin
// commands, one per line: `phase rest|descending|ascending|level|schedule`, `garbage [N]`
// (N random bytes), `baud [S]` (S s garbled as by a wrong baud rate), `disconnect [S]`
// (close the pty, open a new one after S s, re-point --link), `header`, `quit`.
#include <poll.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <thread>

#include "daemon/cli/command.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/options.h"
#include "daemon/cli/stop_signal.h"
#include "daemon/simulated_analyser.h"

namespace physiod::cli {
namespace {

constexpr std::string_view kUsage =
    "gas [--link PATH] [--schedule T:PHASE,...] [--rate X] [--seconds S] [--age Y] [--mass-kg M]\n"
    "       [--seed N] [--no-artefacts]\n"
    "  Prints the pty path, then streams breaths in the breath-csv protocol. PHASE: rest,\n"
    "  descending, ascending, level; T in session seconds (default schedule: rest, then\n"
    "  ascending from 120 s, descending from 300 s, rest from 420 s). --rate X runs X times\n"
    "  faster than real time. --link PATH keeps a symlink to the current pty.\n"
    "  stdin: phase NAME|schedule | garbage [N] | baud [S] | disconnect [S] | header | quit";

int usage(Io& io, const std::string& m) { return usage_failure(io, "simulate", m); }

constexpr OptionSpec kGasOptions[] = {{"--link"}, {"--schedule"}, {"--rate"},    {"--seconds"},
                                      {"--age"},  {"--mass-kg"},  {"--seed"},    {"--no-artefacts", false}};

// One stdin command; false on `quit` or a failed reconnect.
bool command(const std::string& line, daemon::SimulatedAnalyser& sim, Io& io) {
  std::istringstream cmd(line);
  std::string verb, arg;
  cmd >> verb >> arg;
  const auto ms = [&](double dflt) { return std::chrono::milliseconds(static_cast<long>(1000 * to_double(arg).value_or(dflt))); };
  if (verb == "quit") return false;
  if (verb == "phase") {
    if (arg == "schedule") sim.set_phase(std::nullopt);
    else if (const auto p = parse_exercise_phase(arg)) sim.set_phase(p);
    else io.err << "physio simulate: unknown phase '" << arg << "'\n";
  } else if (verb == "garbage") {
    sim.send_garbage(static_cast<std::size_t>(std::clamp(to_int(arg).value_or(200), 1, 65536)));
  } else if (verb == "baud") {
    sim.garble_for(ms(5.0));
  } else if (verb == "header") {
    sim.resend_header();
  } else if (verb == "disconnect") {
    if (const std::string e = sim.disconnect(ms(1.0)); !e.empty()) {
      io.err << "physio simulate: " << e << '\n';
      return false;
    }
    io.out << sim.path() << std::endl;
  } else if (!verb.empty()) {
    io.err << "physio simulate: unknown command '" << verb << "'\n";
  }
  return true;
}

int run_gas(const Args& args, Io& io) {
  daemon::SimulatedAnalyserOptions o;
  o.schedule = {{0, ExercisePhase::rest}, {120, ExercisePhase::ascending}, {300, ExercisePhase::descending}, {420, ExercisePhase::rest}};
  double seconds = -1.0;
  try {
    for (const ParsedOption& opt : parse_options(Args(args.begin() + 1, args.end()), kGasOptions).options) {
      const auto in_range = [&opt](double lo, double hi, std::string_view want) {
        const double v = number_value(opt, want);
        if (!(v >= lo && v <= hi)) bad_value(opt, want);
        return v;
      };
      if (opt.name == "--no-artefacts") {
        o.athlete.artefacts = false;
      } else if (opt.name == "--link") {
        o.link = opt.value;
      } else if (opt.name == "--rate") {
        o.clock = drivers::MonotonicClock::scaled(in_range(1e-3, 1000, "simulated seconds per second, up to 1000"));
      } else if (opt.name == "--seconds") {
        seconds = in_range(1e-3, HUGE_VAL, "seconds > 0");
      } else if (opt.name == "--age") {
        o.athlete.age_years = in_range(10, 90, "years in [10, 90]");
      } else if (opt.name == "--mass-kg") {
        o.athlete.mass_kg = in_range(20, 200, "kg in [20, 200]");
      } else if (opt.name == "--seed") {
        const int seed = integer_value(opt, "an integer >= 0");
        if (seed < 0) bad_value(opt, "an integer >= 0");
        o.athlete.seed = static_cast<std::uint32_t>(seed);
      } else if (opt.name == "--schedule") {
        o.schedule.clear();
        std::stringstream ss(opt.value);
        std::string item;
        while (std::getline(ss, item, ',')) {
          const std::size_t colon = item.find(':');
          const auto t = colon == std::string::npos ? std::nullopt : to_double(item.substr(0, colon));
          const auto p = colon == std::string::npos ? std::nullopt : parse_exercise_phase(item.substr(colon + 1));
          if (!t || !p || (!o.schedule.empty() && *t < o.schedule.back().t_s))
            throw UsageError{"bad schedule entry '" + item + "' (want T:PHASE, T increasing)"};
          o.schedule.push_back({*t, *p});
        }
        if (o.schedule.empty()) throw UsageError{"empty --schedule"};
      }
    }
  } catch (const UsageError& e) {
    return usage(io, e.message);
  }

  std::string error;
  std::optional<daemon::SimulatedAnalyser> sim = daemon::SimulatedAnalyser::open(o, error);
  if (!sim) {
    io.err << "physio simulate: " << error << '\n';
    return kExitFailure;
  }
  io.out << sim->path() << std::endl;
  install_stop_handlers();
  bool stdin_open = true;
  const auto start = std::chrono::steady_clock::now();
  while (!stop_requested()) {
    if (seconds > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= seconds) break;
    pollfd in{0, POLLIN, 0};
    if (stdin_open && ::poll(&in, 1, 0) > 0) {
      std::string line;
      if (!std::getline(io.in, line)) {
        stdin_open = false;  // stdin closed: keep streaming on the schedule
      } else if (!command(line, *sim, io)) {
        break;
      }
    }
    sim->step();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return kExitOk;
}

int run(const Args& args, Io& io) {
  if (args.empty()) return usage(io, "which device? (gas)");
  if (args[0] == "gas") return run_gas(args, io);
  return usage(io, "unknown device '" + args[0] + "' (known: gas)");
}

const Registration kReg{{"simulate", "simulate a device on a pseudo-terminal (gas analyser)", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
