// SIGINT/SIGTERM for physio's long-running subcommands (gas-read, simulate): the handler
// only sets a flag that the command's loop polls, so the loop ends cleanly and prints its
// closing lines.
#pragma once

namespace physiod::cli {

void install_stop_handlers();  // also clears an earlier request
bool stop_requested();

}  // namespace physiod::cli
