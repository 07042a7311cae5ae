// physiod: the stair-session physiology daemon.
#include <csignal>
#include <exception>
#include <iostream>
#include <string>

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
  // The connections and device threads catch their own (api/fault_counters.h); what is
  // left (start-up, shutdown) ends physiod with one line and exit 1, never std::terminate.
  try {
    return physiod::daemon::run_daemon(*parsed.args, log);
  } catch (const std::exception& e) {
    log.error(std::string("physiod: internal error: ") + e.what());
    return 1;
  }
}
