// physiod: the stair-session physiology daemon.
#include <csignal>
#include <iostream>

#include "daemon/command_line.h"
#include "daemon/daemon.h"
#include "physiod_version.h"

int main(int argc, char** argv) {
  std::signal(SIGPIPE, SIG_IGN);
  physiod::daemon::Logger log(std::cerr, physiod::daemon::LogLevel::info);
  const auto parsed = physiod::daemon::parse_command_line(std::vector<std::string>(argv, argv + argc));
  if (!parsed.args) {
    log.error("physiod: " + parsed.error);
    return 2;
  }
  if (parsed.args->help) {
    std::cout << physiod::daemon::usage();
    return 0;
  }
  if (parsed.args->version) {
    std::cout << physiod::kSoftware << '\n';
    return 0;
  }
  return physiod::daemon::run_daemon(*parsed.args, log);
}
