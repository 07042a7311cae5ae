// physiod's configuration: a JSON file of documented defaults, validated at start.
// The table in config.cpp is the one place where keys, types, ranges and defaults live;
// `physiod --help` prints it. Unknown keys, wrong types and out-of-range values are
// refused with one message naming the key.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace physiod::daemon {

struct Config {
  std::string listen = "127.0.0.1:8080";   // host:port of the HTTP/WebSocket server
  std::string database;                    // empty: $STATE_DIRECTORY/physiod.db or ./state/physiod.db
  std::string web_root;                    // empty: the dashboard folder of this build
  bool simulate = false;                   // simulated IMU and gas analyser
  std::string log_level = "info";          // error | warning | info | debug
  std::uint64_t http_body_limit_bytes = 1 << 20;
  struct Imu {
    std::string i2c_bus = "/dev/i2c-1";
    int i2c_address = 0x68;
    std::string drdy_chip = "gpiochip0";
    int drdy_line = -1;                      // -1: no data-ready line, poll on a timer
    int rate_hz = 100;                       // output data rate asked of the chip (1125 / (1 + div) Hz)
  } imu;
  struct Gas {
    std::string port = "/dev/ttyUSB0";
    int baud = 115200;
    std::string protocol = "breath-csv";
    std::string columns;                     // empty: the protocol's own column names
  } gas;
  struct Session {
    int resume_within_s = 60;                // session::SessionManager::kResumeWithin
  } session;
  struct Store {
    int imu_retention_days = 0;              // raw IMU of older sessions deleted at start-up; 0: kept
  } store;
  struct Api {
    std::string token;                       // empty: the state folder's token file (api_token.h)
    bool open_read = false;                  // the watch and health without the token from any peer
  } api;
  struct Tls {
    std::string cert;                        // both set: HTTPS and WSS beside HTTP (api/tls_context.h)
    std::string key;
  } tls;
};

struct ConfigResult {
  std::optional<Config> config;  // set when valid
  std::string error;             // one line naming the key, when not
};

// Validates `j` (an object) on top of the defaults.
ConfigResult config_from_json(const nlohmann::json& j);
// Reads and validates a file; a missing file or a JSON syntax error is an error too.
ConfigResult load_config(const std::filesystem::path& path);

// The keys whose values differ, in the table's order.
std::vector<std::string> changed_keys(const Config& before, const Config& after);
// What SIGHUP applies to a running daemon: the log level, the raw IMU retention, the API
// token and open_read; every other key (a device, the listening address, the database)
// needs a restart.
bool applies_without_restart(std::string_view key);

// Key reference for --help: "key (type, default): description" lines.
std::string config_reference();

}  // namespace physiod::daemon
