// Parsing of physiod's options: --name VALUE or --name=VALUE.
#include "daemon/command_line.h"

#include "daemon/config.h"

namespace physiod::daemon {

CommandLineResult parse_command_line(const std::vector<std::string>& argv) {
  CommandLine c;
  for (std::size_t i = 1; i < argv.size(); ++i) {
    std::string name = argv[i];
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); name.starts_with("--") && eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    auto value = [&]() -> std::optional<std::string> {
      if (inline_value) return inline_value;
      if (i + 1 < argv.size()) return argv[++i];
      return std::nullopt;
    };
    std::optional<std::string>* target = nullptr;
    if (name == "--config") target = &c.config_path;
    else if (name == "--db") target = &c.database;
    else if (name == "--listen") target = &c.listen;
    if (target) {
      *target = value();
      if (!*target) return {std::nullopt, "option " + name + " needs a value"};
      continue;
    }
    bool* flag = nullptr;
    if (name == "--simulate") flag = &c.simulate;
    else if (name == "--version") flag = &c.version;
    else if (name == "--help" || name == "-h") flag = &c.help;
    if (!flag) return {std::nullopt, "unknown option '" + argv[i] + "' (see --help)"};
    if (inline_value) return {std::nullopt, "option " + name + " takes no value"};
    *flag = true;
  }
  return {c, {}};
}

std::string usage() {
  return "usage: physiod [--config FILE] [--db FILE] [--listen HOST:PORT] [--simulate] [--version] [--help]\n"
         "\n"
         "  --config FILE       JSON configuration (keys below; all optional)\n"
         "  --db FILE           SQLite database (overrides 'database')\n"
         "  --listen HOST:PORT  HTTP/WebSocket address (overrides 'listen'; port 0: any free port)\n"
         "  --simulate          simulated IMU and gas analyser (overrides 'simulate')\n"
         "  --version           print the version and exit\n"
         "\n"
         "configuration keys and defaults (nested JSON objects for dotted keys):\n" +
         config_reference() +
         "\nexit codes: 0 stopped cleanly, 1 runtime failure, 2 bad command line or configuration\n";
}

}  // namespace physiod::daemon
