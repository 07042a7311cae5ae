// A simulated breath-by-breath gas analyser on a pseudo-terminal: a virtual athlete
// (model/kinetics/virtual_athlete.h) whose breaths are written in the "breath-csv"
// protocol to a pty master, so that readers use the real termios driver on the slave.
// Used by `physio simulate gas` (with faults on command) and by physiod --simulate.
// Not thread-safe: one owner calls step() periodically (every 20 ms or so).
#pragma once

#include <chrono>
#include <functional>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/monotonic_clock.h"
#include "model/common/rng.h"
#include "model/kinetics/virtual_athlete.h"

namespace physiod::daemon {

class SimulatedAthlete;  // simulated_athlete.h

struct PhaseStep {
  double t_s;  // session time from which the phase holds
  ExercisePhase phase;
};

struct SimulatedAnalyserOptions {
  kinetics::AthleteOptions athlete;
  std::vector<PhaseStep> schedule{{0, ExercisePhase::rest}};
  double repeat_s = 0.0;   // > 0: the schedule repeats with this period (daemon's endless session)
  drivers::MonotonicClock clock;  // session_time_s()'s (accelerated for physiod --simulate --speed)
  std::string link;        // if set: a symlink kept pointing at the current pty
  // Set: the virtual athlete's phase is this athlete's activity at its now_s() (closed
  // loop: it obeys the coach), and `schedule` is not used.
  std::shared_ptr<SimulatedAthlete> follow;
  // Set: told every breath written to the pty (as printed), with the clock's ns when it
  // was written (the truth a simulated session is checked against).
  std::function<void(std::int64_t sent_ns, const signal::BreathRecord& b)> on_sent;
};

class SimulatedAnalyser {
 public:
  // The pty is open (and the link made) on success; otherwise `error` says why.
  static std::optional<SimulatedAnalyser> open(const SimulatedAnalyserOptions& options, std::string& error);
  SimulatedAnalyser(SimulatedAnalyser&&) noexcept;
  SimulatedAnalyser& operator=(SimulatedAnalyser&&) = delete;
  ~SimulatedAnalyser();  // closes the pty and removes the link

  const std::string& path() const { return path_; }  // the current pty slave
  double session_time_s() const;

  // Advances the athlete to now and writes the breaths that ended. The header is sent
  // once a reader has had the slave open for 200 ms (a reader flushes its input when it
  // opens), and again every 100 breaths; breaths while nobody listens are lost.
  void step();

  // Live control and faults.
  void set_phase(std::optional<ExercisePhase> phase);  // nullopt: back to the schedule (or `follow`)
  void send_garbage(std::size_t bytes);
  void garble_for(std::chrono::milliseconds d);           // as a wrong baud rate would
  void resend_header();
  // Closes the pty, waits, opens a new one (re-pointing the link). Empty on success.
  std::string disconnect(std::chrono::milliseconds down);

 private:
  SimulatedAnalyser(const SimulatedAnalyserOptions& options, int master, std::string path);
  bool write(const std::string& bytes);  // false when the pty did not take them all
  bool reader_present() const;

  SimulatedAnalyserOptions options_;
  int master_ = -1;
  std::string path_;
  kinetics::VirtualAthlete athlete_;
  Rng noise_;
  std::optional<ExercisePhase> live_phase_;
  std::int64_t start_ns_ = 0;  // options_.clock at construction: session time 0
  std::chrono::steady_clock::time_point reader_since_{}, garble_until_{};
  bool had_reader_ = false, header_due_ = true;
  int breaths_since_header_ = 0;
};

// Opens a pty master with its slave set to raw mode; returns the fd (or -1, with `error`).
int open_raw_pty(std::string& slave_path, std::string& error);

}  // namespace physiod::daemon
