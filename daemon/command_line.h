// physiod's command line. Options override the configuration file.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace physiod::daemon {

struct CommandLine {
  std::optional<std::string> config_path;
  std::optional<std::string> database;
  std::optional<std::string> listen;
  bool simulate = false;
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
