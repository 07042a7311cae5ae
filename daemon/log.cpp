// One line per message, prefixed with its syslog priority.
#include "daemon/log.h"

#include "model/text/utf8.h"

namespace physiod::daemon {

void Logger::log(LogLevel level, std::string_view message) {
  if (static_cast<int>(level) > static_cast<int>(threshold_)) return;
  // Messages often quote outside text (a peer's request, a device's line, a file's
  // column): escaped here, so every message is one line of valid UTF-8 for journald.
  const std::string line = text::escape_for_line(message);
  std::lock_guard lock(mutex_);
  out_ << '<' << static_cast<int>(level) << '>' << line << '\n' << std::flush;
}

}  // namespace physiod::daemon
