// Simulated gas analyser on a pseudo-terminal (see simulated_analyser.h).
#include "daemon/simulated_analyser.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <thread>
#include <utility>

#include "daemon/simulated_athlete.h"
#include "drivers/gas/breath_text_protocol.h"

namespace physiod::daemon {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// The resolution an analyser prints: t to 0.01 s, gas flows to 0.1 ml/min, the rest to 3
// decimals. Dividing by steps per unit (not multiplying by the step) gives the double
// nearest the printed decimal, which prints back as that decimal.
signal::BreathRecord as_printed(signal::BreathRecord b) {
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
  if (!ec) fs::rename(tmp, link, ec);  // atomic: a reader sees the old pty or the new one
  if (ec) error = "cannot point " + link + " at " + target + ": " + ec.message();
  return !ec;
}

}  // namespace

int open_raw_pty(std::string& slave_path, std::string& error) {
  const int fd = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  char name[128];
  if (fd < 0 || grantpt(fd) != 0 || unlockpt(fd) != 0 || ptsname_r(fd, name, sizeof name) != 0) {
    error = std::string("cannot create a pseudo-terminal: ") + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return -1;
  }
  // Raw from the start, so that nothing is echoed or translated before a reader sets it.
  if (const int s = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC); s >= 0) {
    termios tio{};
    if (tcgetattr(s, &tio) == 0) {
      cfmakeraw(&tio);
      tcsetattr(s, TCSANOW, &tio);
    }
    ::close(s);
  }
  slave_path = name;
  return fd;
}

std::optional<SimulatedAnalyser> SimulatedAnalyser::open(const SimulatedAnalyserOptions& options, std::string& error) {
  std::string path;
  const int fd = open_raw_pty(path, error);
  if (fd < 0) return std::nullopt;
  if (!point_link(options.link, path, error)) {
    ::close(fd);
    return std::nullopt;
  }
  return SimulatedAnalyser(options, fd, path);
}

SimulatedAnalyser::SimulatedAnalyser(const SimulatedAnalyserOptions& options, int master, std::string path)
    : options_(options), master_(master), path_(std::move(path)), athlete_(options.athlete),
      noise_(options.athlete.seed + 1), start_ns_(options.clock.now_ns()) {}

SimulatedAnalyser::SimulatedAnalyser(SimulatedAnalyser&& o) noexcept
    : options_(std::move(o.options_)), master_(std::exchange(o.master_, -1)), path_(std::move(o.path_)),
      athlete_(std::move(o.athlete_)), noise_(o.noise_), live_phase_(o.live_phase_), start_ns_(o.start_ns_),
      reader_since_(o.reader_since_), garble_until_(o.garble_until_), had_reader_(o.had_reader_),
      header_due_(o.header_due_), breaths_since_header_(o.breaths_since_header_) {
  o.options_.link.clear();
}

SimulatedAnalyser::~SimulatedAnalyser() {
  if (master_ >= 0) ::close(master_);
  if (!options_.link.empty()) {
    std::error_code ec;
    fs::remove(options_.link, ec);
  }
}

double SimulatedAnalyser::session_time_s() const {
  return static_cast<double>(options_.clock.now_ns() - start_ns_) * 1e-9;
}

bool SimulatedAnalyser::reader_present() const {
  // With no slave open, the master reports a hang-up.
  pollfd p{master_, POLLOUT, 0};
  return ::poll(&p, 1, 0) >= 0 && !(p.revents & POLLHUP);
}

bool SimulatedAnalyser::write(const std::string& bytes) {
  std::string out = bytes;
  if (Clock::now() < garble_until_) {
    for (char& c : out) c = static_cast<char>(noise_.below(256));
  }
  // What the pty does not take now is lost, as on a line with nobody listening.
  return ::write(master_, out.data(), out.size()) == static_cast<ssize_t>(out.size());
}

void SimulatedAnalyser::step() {
  const double t_s = session_time_s();
  const bool reader = reader_present();
  if (reader && !had_reader_) reader_since_ = Clock::now();
  if (!reader) header_due_ = true;
  had_reader_ = reader;
  if (reader && header_due_ && Clock::now() - reader_since_ > std::chrono::milliseconds(200)) {
    write(drivers::gas::format_breath_header() + "\r\n");
    header_due_ = false;
    breaths_since_header_ = 0;
  }
  const double in_cycle = options_.repeat_s > 0 ? std::fmod(t_s, options_.repeat_s) : t_s;
  ExercisePhase phase = options_.schedule.front().phase;
  for (const PhaseStep& s : options_.schedule)
    if (in_cycle >= s.t_s) phase = s.phase;
  if (options_.follow) phase = phase_of(options_.follow->activity_at(options_.follow->now_s()));
  if (live_phase_) phase = *live_phase_;
  for (const signal::BreathRecord& b : athlete_.advance_to(t_s, phase)) {
    if (!reader || header_due_) continue;
    const signal::BreathRecord printed = as_printed(b);
    const bool garbled = Clock::now() < garble_until_;
    const bool sent = write(drivers::gas::format_breath_line(printed) + "\r\n");
    if (sent && !garbled && options_.on_sent) options_.on_sent(options_.clock.now_ns(), printed);
    if (++breaths_since_header_ >= 100) header_due_ = true;
  }
  char sink[256];  // discard anything the slave side wrote
  while (::read(master_, sink, sizeof sink) > 0) {
  }
}

void SimulatedAnalyser::set_phase(std::optional<ExercisePhase> phase) { live_phase_ = phase; }

void SimulatedAnalyser::send_garbage(std::size_t bytes) {
  std::string g(bytes, '\0');
  for (char& c : g) c = static_cast<char>(noise_.below(256));
  if (::write(master_, g.data(), g.size()) < 0) return;
}

void SimulatedAnalyser::garble_for(std::chrono::milliseconds d) { garble_until_ = Clock::now() + d; }

void SimulatedAnalyser::resend_header() { header_due_ = true; }

std::string SimulatedAnalyser::disconnect(std::chrono::milliseconds down) {
  ::close(master_);
  master_ = -1;
  std::this_thread::sleep_for(down);
  std::string error;
  master_ = open_raw_pty(path_, error);
  if (master_ < 0) return error;
  if (!point_link(options_.link, path_, error)) return error;
  had_reader_ = false;
  header_due_ = true;
  return {};
}

}  // namespace physiod::daemon
