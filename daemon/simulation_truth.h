// The truth record of physiod --simulate --simulate-truth FILE: what the simulators did,
// one JSON object per line, so that a test can check a whole simulated session (phases,
// cues, breaths) against what really happened, through the daemon's own outputs alone.
//   {"class":"plan","start_ns":..,"end_ns":..,"phase":"ascending"}  a segment of the
//       simulated athlete's plan (simulated_athlete.h), its exercise phase (a landing's
//       turn is `level`), in time order
//   {"class":"breath","sent_ns":..,"t_s":..,"vo2_ml_min":..,"vco2_ml_min":..,"hr_bpm":..}
//       a breath the simulated analyser wrote to its pty, as printed (t_s on the
//       analyser's clock)
// Times are the daemon's monotonic clock in ns (drivers/monotonic_clock.h); a session's
// start event stores the same clock at its t_s = 0 (`clock_ns`). Each line is flushed
// when written, so a killed daemon leaves whole lines. Only with --simulate.
// Thread-safe: the IMU thread (the plan) and the gas thread (the breaths) write to it.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

#include "model/common/exercise_phase.h"
#include "model/signal/breath_record.h"

namespace physiod::daemon {

class SimulationTruth {
 public:
  // Opens (truncates) the file; std::runtime_error naming it when it cannot.
  explicit SimulationTruth(const std::string& path);

  void plan(std::int64_t start_ns, std::int64_t end_ns, ExercisePhase phase);
  void breath(std::int64_t sent_ns, const signal::BreathRecord& b);

 private:
  void line(const std::string& text);

  std::mutex mutex_;  // guards the file
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_;
};

}  // namespace physiod::daemon
