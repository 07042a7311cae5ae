// One line per message, prefixed with its syslog priority.
#include "daemon/log.h"

namespace physiod::daemon {

void Logger::log(LogLevel level, std::string_view message) {
  if (static_cast<int>(level) > static_cast<int>(threshold_)) return;
  std::lock_guard lock(mutex_);
  out_ << '<' << static_cast<int>(level) << '>' << message << '\n' << std::flush;
}

}  // namespace physiod::daemon
