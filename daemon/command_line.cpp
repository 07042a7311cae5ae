// Parsing of physiod's options: --name VALUE or --name=VALUE.
#include "daemon/command_line.h"

#include <cmath>
#include <exception>
#include <string>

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
    if (name == "--speed") {
      const std::optional<std::string> v = value();
      if (!v) return {std::nullopt, "option --speed needs a value"};
      std::size_t used = 0;
      double k = 0;
      try {
        k = std::stod(*v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v->size() || !(k >= 1.0 && k <= kMaxSpeed))
        return {std::nullopt, "option --speed: '" + *v + "' is not a number from 1 to " + std::to_string(static_cast<int>(kMaxSpeed))};
      c.speed = k;
      continue;
    }
    if (name == "--simulate-bus-drop") {
      const std::optional<std::string> v = value();
      const std::size_t colon = v ? v->find(':') : std::string::npos;
      double at = -1, span = -1;
      try {
        std::size_t a = 0, b = 0;
        if (colon != std::string::npos) {
          at = std::stod(v->substr(0, colon), &a);
          span = std::stod(v->substr(colon + 1), &b);
          if (a != colon || b != v->size() - colon - 1) at = -1;
        }
      } catch (const std::exception&) {
        at = -1;
      }
      if (!(at >= 0 && span > 0 && std::isfinite(at) && std::isfinite(span)))
        return {std::nullopt, "option --simulate-bus-drop: '" + v.value_or("") + "' is not AT:FOR (seconds, AT >= 0, FOR > 0)"};
      c.simulate_bus_drop = std::pair{at, span};
      continue;
    }
    std::optional<std::string>* target = nullptr;
    if (name == "--config") target = &c.config_path;
    else if (name == "--db") target = &c.database;
    else if (name == "--listen") target = &c.listen;
    else if (name == "--simulate-truth") target = &c.simulate_truth;
    else if (name == "--simulate-imu-errors") target = &c.simulate_imu_errors;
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
  return "usage: physiod [--config FILE] [--db FILE] [--listen HOST:PORT] [--simulate [--speed K] [--simulate-truth FILE]]\n"
         "               [--simulate-bus-drop AT:FOR] [--simulate-imu-errors FILE] [--version] [--help]\n"
         "\n"
         "  --config FILE       JSON configuration (keys below; all optional)\n"
         "  --db FILE           SQLite database (overrides 'database'); its folder is the state folder\n"
         "  --listen HOST:PORT  HTTP/WebSocket address (overrides 'listen'; port 0: any free port)\n"
         "  --simulate          simulated IMU and gas analyser (overrides 'simulate')\n"
         "  --speed K           with --simulate: devices and session clock K times real time (1-100)\n"
         "  --simulate-truth F  with --simulate: write what the simulators did to F (JSON lines)\n"
         "  --simulate-bus-drop AT:FOR  with --simulate: the IMU bus stuck from AT s for FOR s\n"
         "  --simulate-imu-errors F  with --simulate: the IMU reads raw = D v + b per sensor, from F:\n"
         "                      {\"accel\": {\"D\": 3x3, \"b\": [m/s^2]}, \"mag\": {\"D\": 3x3, \"b\": [uT]}}\n"
         "  --version           print the version and exit\n"
         "\n"
         "API token: every write and export needs it (Authorization: Bearer TOKEN; ?token=TOKEN on\n"
         "the watch and on downloads); the watch and health need it only from other hosts than\n"
         "loopback (unless api.open_read). It is the key api.token, else the file 'token' in the\n"
         "state folder, made at the first start with 32 random bytes (mode 0600; a token file with\n"
         "any group or other permission is refused: chmod 600 it). 'physio token' prints it with\n"
         "the dashboard URL. SIGHUP re-reads it.\n"
         "\n"
         "configuration keys and defaults (nested JSON objects for dotted keys):\n" +
         config_reference() +
         "\nexit codes: 0 stopped cleanly, 1 runtime failure (database, socket, token file), 2 bad command line or\n"
         "configuration\n";
}

}  // namespace physiod::daemon
