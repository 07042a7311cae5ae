// Logging to stderr with syslog priority prefixes ("<3>" error ... "<7>" debug), which
// journald turns into levels (sd-daemon(3)). One Logger is made in main and passed down.
// A message is written as one line of valid UTF-8 whatever it holds (control bytes and
// invalid bytes as \xNN: model/text/utf8.h).
#pragma once

#include <mutex>
#include <ostream>
#include <string_view>

namespace physiod::daemon {

enum class LogLevel { error = 3, warning = 4, info = 6, debug = 7 };

class Logger {
 public:
  Logger(std::ostream& out, LogLevel threshold) : out_(out), threshold_(threshold) {}
  void set_threshold(LogLevel l) { threshold_ = l; }

  void log(LogLevel level, std::string_view message);
  void error(std::string_view m) { log(LogLevel::error, m); }
  void warning(std::string_view m) { log(LogLevel::warning, m); }
  void info(std::string_view m) { log(LogLevel::info, m); }
  void debug(std::string_view m) { log(LogLevel::debug, m); }

 private:
  std::ostream& out_;
  LogLevel threshold_;
  std::mutex mutex_;
};

}  // namespace physiod::daemon
