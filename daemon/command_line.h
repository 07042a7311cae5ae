// physiod's command line. Options override the configuration file.
#pragma once

#include <optional>
#include <utility>
#include <string>
#include <vector>

namespace physiod::daemon {

// --speed's ceiling: at 100 the IMU model makes 10 samples per 1-ms simulation step at
// 102 Hz and a 12-minute session runs in 7 s, past what a test needs.
inline constexpr double kMaxSpeed = 100.0;

struct CommandLine {
  std::optional<std::string> config_path;
  std::optional<std::string> database;
  std::optional<std::string> listen;
  bool simulate = false;
  // --simulate only: the simulated devices and the session clock run this many times
  // faster than real time (drivers/monotonic_clock.h); 1 to kMaxSpeed.
  double speed = 1.0;
  // --simulate only: where the simulators write their truth (simulation_truth.h).
  std::optional<std::string> simulate_truth;
  std::optional<std::string> simulate_imu_errors;  // a JSON file: the simulated IMU's sensor errors
  // --simulate only: the simulated IMU bus stuck from AT for FOR seconds of the daemon's
  // clock (a bus drop), as --simulate-bus-drop AT:FOR.
  std::optional<std::pair<double, double>> simulate_bus_drop;
  bool version = false;
  bool help = false;
};

struct CommandLineResult {
  std::optional<CommandLine> args;
  std::string error;
};

CommandLineResult parse_command_line(const std::vector<std::string>& argv);

std::string usage();

}  // namespace physiod::daemon
