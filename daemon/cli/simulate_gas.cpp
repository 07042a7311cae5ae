// physio simulate gas: a breath-by-breath gas analyser on a pseudo-terminal, for field
// rehearsal and tests. A virtual athlete (model/kinetics/virtual_athlete.h) follows an
// exercise-phase schedule or live commands on stdin; its breaths go out in the
// "breath-csv" protocol (drivers/gas/breath_text_protocol.h) on the pty master, so that
// `physio gas-read` or the daemon read them through the real termios driver.
//
// stdout: the pty's path on the first line (and again after each reconnect). stdin
// commands, one per line: `phase rest|descending|ascending|level`, `garbage [N]` (N
// random bytes, control bytes included), `baud [S]` (S s of bytes garbled as by a wrong
// baud rate), `disconnect [S]` (close the pty, reopen a new one after S s and re-point
// --link), `header` (send the header again), `quit`.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <random>
#include <sstream>
#include <thread>
#include <utility>

#include "daemon/cli/command.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/stop_signal.h"
#include "drivers/gas/breath_text_protocol.h"
#include "model/kinetics/virtual_athlete.h"

namespace physiod::cli {
namespace {

namespace fs = std::filesystem;
using kinetics::Phase;
using Clock = std::chrono::steady_clock;

constexpr std::string_view kUsage =
    "gas [--link PATH] [--schedule T:PHASE,...] [--rate X] [--seconds S] [--age Y] [--mass-kg M]\n"
    "       [--seed N] [--no-artefacts]\n"
    "  Prints the pty path, then streams breaths in the breath-csv protocol. PHASE: rest,\n"
    "  descending, ascending, level; T in session seconds (default schedule: rest, then\n"
    "  ascending from 120 s, descending from 300 s, rest from 420 s). --rate X runs X times\n"
    "  faster than real time. --link PATH keeps a symlink to the current pty.\n"
    "  stdin: phase NAME | garbage [N] | baud [S] | disconnect [S] | header | quit";

std::optional<Phase> parse_phase(std::string_view s) {
  if (s == "rest") return Phase::rest;
  if (s == "descending") return Phase::descending;
  if (s == "ascending") return Phase::ascending;
  if (s == "level") return Phase::level;
  return std::nullopt;
}

struct Step {
  double t_s;
  Phase phase;
};

// The pty master, with the slave set to raw mode once so that nothing is echoed or
// translated before a reader configures it.
class Pty {
 public:
  static std::optional<Pty> open(std::string& error) {
    const int fd = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0 || grantpt(fd) != 0 || unlockpt(fd) != 0) {
      error = std::string("cannot create a pseudo-terminal: ") + std::strerror(errno);
      if (fd >= 0) ::close(fd);
      return std::nullopt;
    }
    char name[128];
    if (ptsname_r(fd, name, sizeof name) != 0) {
      error = "ptsname failed";
      ::close(fd);
      return std::nullopt;
    }
    if (const int s = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC); s >= 0) {
      termios tio{};
      if (tcgetattr(s, &tio) == 0) {
        cfmakeraw(&tio);
        tcsetattr(s, TCSANOW, &tio);
      }
      ::close(s);
    }
    return Pty(fd, name);
  }
  Pty(Pty&& o) noexcept : fd_(std::exchange(o.fd_, -1)), path_(std::move(o.path_)) {}
  Pty& operator=(Pty&& o) noexcept {
    std::swap(fd_, o.fd_);
    std::swap(path_, o.path_);
    return *this;
  }
  ~Pty() {
    if (fd_ >= 0) ::close(fd_);
  }
  const std::string& path() const { return path_; }
  // A reader has the slave open: the master then no longer reports a hang-up.
  bool reader_present() const {
    pollfd p{fd_, POLLOUT, 0};
    return ::poll(&p, 1, 0) >= 0 && !(p.revents & POLLHUP);
  }
  // Writes what the pty takes now; a full buffer (no reader) drops the rest.
  std::size_t write(std::string_view bytes) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }
  void drain() {  // discard anything the slave side wrote
    char buf[256];
    while (::read(fd_, buf, sizeof buf) > 0) {
    }
  }

 private:
  Pty(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_;
  std::string path_;
};

// The resolution an analyser prints: t to 0.01 s, gas flows to 0.1 ml/min, the rest to 3 decimals.
signal::BreathRecord as_printed(signal::BreathRecord b) {
  // Divide by the number of steps per unit (not multiply by the step), so that the result
  // is the double nearest the printed decimal and prints back as that decimal.
  auto round = [](std::optional<double>& v, double per_unit) {
    if (v) v = std::round(*v * per_unit) / per_unit;
  };
  b.t_s = std::round(b.t_s * 100.0) / 100.0;
  round(b.vo2_ml_min, 10.0);
  round(b.vco2_ml_min, 10.0);
  for (std::optional<double>* v : {&b.hr_bpm, &b.rf_bpm, &b.vt_l, &b.ve_l_min, &b.feo2_pct, &b.feco2_pct, &b.rer})
    round(*v, 1000.0);
  return b;
}

bool point_link(const std::string& link, const std::string& target, std::string& error) {
  if (link.empty()) return true;
  const fs::path tmp = link + ".tmp";
  std::error_code ec;
  fs::remove(tmp, ec);
  fs::create_symlink(target, tmp, ec);
  if (!ec) fs::rename(tmp, link, ec);  // atomic: a reader sees the old or the new pty
  if (ec) error = "cannot point " + link + " at " + target + ": " + ec.message();
  return !ec;
}

int usage(Io& io, const std::string& m) {
  io.err << "physio simulate: " << m << " (usage: physio help simulate)\n";
  return kExitUsage;
}

int run_gas(const Args& args, Io& io) {
  kinetics::AthleteOptions athlete;
  std::vector<Step> schedule{{0, Phase::rest}, {120, Phase::ascending}, {300, Phase::descending}, {420, Phase::rest}};
  std::string link;
  double rate = 1.0, seconds = -1.0;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--no-artefacts") {
      athlete.artefacts = false;
      continue;
    }
    if (i + 1 >= args.size()) return usage(io, a + ": missing value or unknown option");
    const std::string& v = args[++i];
    const auto num = to_double(v);
    if (a == "--link") {
      link = v;
    } else if (a == "--rate" && num && *num > 0 && *num <= 1000) {
      rate = *num;
    } else if (a == "--seconds" && num && *num > 0) {
      seconds = *num;
    } else if (a == "--age" && num && *num >= 10 && *num <= 90) {
      athlete.age_years = *num;
    } else if (a == "--mass-kg" && num && *num >= 20 && *num <= 200) {
      athlete.mass_kg = *num;
    } else if (a == "--seed" && to_int(v) && *to_int(v) >= 0) {
      athlete.seed = static_cast<std::uint32_t>(*to_int(v));
    } else if (a == "--schedule") {
      schedule.clear();
      std::stringstream ss(v);
      std::string item;
      while (std::getline(ss, item, ',')) {
        const std::size_t colon = item.find(':');
        const auto t = colon == std::string::npos ? std::nullopt : to_double(item.substr(0, colon));
        const auto p = colon == std::string::npos ? std::nullopt : parse_phase(item.substr(colon + 1));
        if (!t || !p || (!schedule.empty() && *t < schedule.back().t_s))
          return usage(io, "bad schedule entry '" + item + "' (want T:PHASE, T increasing)");
        schedule.push_back({*t, *p});
      }
      if (schedule.empty()) return usage(io, "empty --schedule");
    } else {
      return usage(io, "bad option or value: " + a + " " + v);
    }
  }

  std::string error;
  std::optional<Pty> pty = Pty::open(error);
  if (!pty || !point_link(link, pty->path(), error)) {
    io.err << "physio simulate: " << error << '\n';
    return kExitFailure;
  }
  io.out << pty->path() << std::endl;

  install_stop_handlers();
  kinetics::VirtualAthlete sim(athlete);
  std::mt19937 noise(athlete.seed + 1);
  std::optional<Phase> live_phase;
  bool stdin_open = true, had_reader = false;
  int breaths_since_header = 0;
  Clock::time_point reader_since{}, garble_until{};
  const Clock::time_point start = Clock::now();
  std::string pending_header = drivers::gas::format_breath_header() + "\r\n";
  auto garble = [&](std::string s) {
    std::uniform_int_distribution<int> byte(0, 255);
    for (char& c : s) c = static_cast<char>(byte(noise));
    return s;
  };
  auto send = [&](const std::string& s) { pty->write(Clock::now() < garble_until ? garble(s) : s); };

  while (!stop_requested()) {
    const double t_s = std::chrono::duration<double>(Clock::now() - start).count() * rate;
    if (seconds > 0 && t_s / rate >= seconds) break;
    // Commands.
    pollfd in{0, POLLIN, 0};
    if (stdin_open && ::poll(&in, 1, 0) > 0) {
      std::string line;
      if (!std::getline(io.in, line)) {
        stdin_open = false;
      } else {
        std::istringstream cmd(line);
        std::string verb, arg;
        cmd >> verb >> arg;
        if (verb == "quit") break;
        if (verb == "phase" && parse_phase(arg)) live_phase = parse_phase(arg);
        if (verb == "header") pending_header = drivers::gas::format_breath_header() + "\r\n";
        if (verb == "garbage") {
          const int n = to_int(arg).value_or(200);
          pty->write(garble(std::string(static_cast<std::size_t>(std::clamp(n, 1, 65536)), '\0')));
        }
        if (verb == "baud") garble_until = Clock::now() + std::chrono::milliseconds(
                                               static_cast<long>(1000 * to_double(arg).value_or(5.0)));
        if (verb == "disconnect") {
          pty.reset();
          std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<long>(1000 * to_double(arg).value_or(1.0))));
          pty = Pty::open(error);
          if (!pty || !point_link(link, pty->path(), error)) {
            io.err << "physio simulate: " << error << '\n';
            return kExitFailure;
          }
          io.out << pty->path() << std::endl;
          had_reader = false;
          pending_header = drivers::gas::format_breath_header() + "\r\n";
        }
      }
    }
    // A reader that just opened flushes its input: send the header once it has settled.
    const bool reader = pty->reader_present();
    if (reader && !had_reader) reader_since = Clock::now();
    if (!reader) pending_header = drivers::gas::format_breath_header() + "\r\n";
    had_reader = reader;
    if (reader && !pending_header.empty() && Clock::now() - reader_since > std::chrono::milliseconds(200)) {
      send(pending_header);
      pending_header.clear();
      breaths_since_header = 0;
    }
    Phase phase = schedule.front().phase;
    for (const Step& s : schedule)
      if (t_s >= s.t_s) phase = s.phase;
    if (live_phase) phase = *live_phase;
    for (const signal::BreathRecord& b : sim.advance_to(t_s, phase)) {
      if (!reader || !pending_header.empty()) continue;  // nobody listening: the breath is lost, as on a real line
      send(drivers::gas::format_breath_line(as_printed(b)) + "\r\n");
      if (++breaths_since_header >= 100) pending_header = drivers::gas::format_breath_header() + "\r\n";
    }
    pty->drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!link.empty()) {
    std::error_code ec;
    fs::remove(link, ec);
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
