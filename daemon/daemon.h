// The physiod process: configuration, database, HTTP server, signals, systemd notify.
#pragma once

#include "daemon/command_line.h"
#include "daemon/log.h"

namespace physiod::daemon {

// Runs until SIGTERM or SIGINT. Returns the process exit code (0 clean stop,
// 1 runtime failure, 2 bad configuration).
int run_daemon(const CommandLine& args, Logger& log);

}  // namespace physiod::daemon
