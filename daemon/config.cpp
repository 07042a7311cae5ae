// The configuration schema as data, and its validator.
#include "daemon/config.h"

#include <fstream>
#include <iterator>
#include <functional>
#include <limits>
#include <sstream>
#include <string_view>

#include "api/bearer.h"
#include "api/json_text.h"

namespace physiod::daemon {
namespace {

using nlohmann::json;

enum class Kind { string, boolean, integer };

struct Field {
  std::string_view key;  // dotted path: "http.body_limit_bytes"
  Kind kind;
  double min = 0, max = 0;                   // integers: inclusive range
  std::vector<std::string_view> choices;     // strings: allowed values (empty: any)
  std::function<void(Config&, const json&)> set;
  std::function<std::string(const Config&)> show;
  std::string_view doc;
  // A check beyond the kind's (empty: none): the reason `v` is refused, or empty.
  std::function<std::string(const json&)> validate = {};
};

std::string quote(const std::string& s) { return '"' + s + '"'; }

const std::vector<Field>& fields() {
  static const std::vector<Field> kFields = {
      {"listen", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.listen = v; },
       [](const Config& c) { return quote(c.listen); }, "host:port of the HTTP and WebSocket server (port 0: any free port)"},
      {"database", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.database = v; },
       [](const Config& c) { return quote(c.database); }, "SQLite file; empty: $STATE_DIRECTORY/physiod.db, else ./state/physiod.db"},
      {"web_root", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.web_root = v; },
       [](const Config& c) { return quote(c.web_root); }, "dashboard folder; empty: the web/ folder of this build"},
      {"simulate", Kind::boolean, 0, 0, {}, [](Config& c, const json& v) { c.simulate = v; },
       [](const Config& c) { return std::string(c.simulate ? "true" : "false"); }, "simulated IMU and gas analyser instead of hardware"},
      {"log_level", Kind::string, 0, 0, {"error", "warning", "info", "debug"},
       [](Config& c, const json& v) { c.log_level = v; }, [](const Config& c) { return quote(c.log_level); },
       "lowest priority written to stderr"},
      {"http.body_limit_bytes", Kind::integer, 1, 64.0 * 1024 * 1024, {},
       [](Config& c, const json& v) { c.http_body_limit_bytes = v; },
       [](const Config& c) { return std::to_string(c.http_body_limit_bytes); }, "largest request body accepted (else 413)"},
      {"imu.i2c_bus", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.imu.i2c_bus = v; },
       [](const Config& c) { return quote(c.imu.i2c_bus); }, "i2c-dev device of the IMU"},
      {"imu.i2c_address", Kind::integer, 0x08, 0x77, {}, [](Config& c, const json& v) { c.imu.i2c_address = v; },
       [](const Config& c) { return std::to_string(c.imu.i2c_address); }, "7-bit I2C address (ICM-20948: 104 or 105)"},
      {"imu.drdy_chip", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.imu.drdy_chip = v; },
       [](const Config& c) { return quote(c.imu.drdy_chip); }, "GPIO chip of the data-ready line"},
      {"imu.drdy_line", Kind::integer, -1, 1023, {}, [](Config& c, const json& v) { c.imu.drdy_line = v; },
       [](const Config& c) { return std::to_string(c.imu.drdy_line); }, "GPIO line offset of the data-ready line; -1: none (timer)"},
      {"imu.rate_hz", Kind::integer, 5, 1125, {}, [](Config& c, const json& v) { c.imu.rate_hz = v; },
       [](const Config& c) { return std::to_string(c.imu.rate_hz); }, "IMU output data rate, Hz (the chip runs at the nearest 1125/(1+div): 102.3 for 100)"},
      {"gas.port", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.gas.port = v; },
       [](const Config& c) { return quote(c.gas.port); }, "serial device of the gas analyser (/dev/serial/by-id/... accepted)"},
      {"gas.baud", Kind::integer, 1200, 4000000, {}, [](Config& c, const json& v) { c.gas.baud = v; },
       [](const Config& c) { return std::to_string(c.gas.baud); }, "serial baud rate (a standard rate: 9600, 19200, 38400, 57600, 115200, ...)"},
      {"gas.protocol", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.gas.protocol = v; },
       [](const Config& c) { return quote(c.gas.protocol); }, "analyser protocol (drivers/gas/protocols.cpp; breath-csv: delimited text with a header)"},
      {"gas.columns", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.gas.columns = v; },
       [](const Config& c) { return quote(c.gas.columns); }, "column map for other analysers' names: field=NAME or field=#N, comma separated; empty: COSMED names"},
      {"session.resume_within_s", Kind::integer, 0, 3600, {},
       [](Config& c, const json& v) { c.session.resume_within_s = v; },
       [](const Config& c) { return std::to_string(c.session.resume_within_s); },
       "a session left running by a crash resumes when physiod is back within this many seconds of its last commit (same boot); later it is marked interrupted"},
      {"store.imu_retention_days", Kind::integer, 0, 36500, {},
       [](Config& c, const json& v) { c.store.imu_retention_days = v; },
       [](const Config& c) { return std::to_string(c.store.imu_retention_days); },
       "days of raw IMU kept: at start-up the raw IMU chunks of sessions started longer ago are deleted (breaths, events and models are kept); 0: kept for ever"},
      {"api.token", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.api.token = v; },
       [](const Config& c) { return quote(c.api.token); },
       "the API token every write and export needs (Authorization: Bearer TOKEN, or ?token= on the watch and downloads); empty: the token file next to the database, made at the first start (mode 0600)",
       [](const json& v) {
         const std::string t = v;
         return t.empty() ? std::string() : api::token_syntax_error(t);
       }},
      {"api.open_read", Kind::boolean, 0, 0, {}, [](Config& c, const json& v) { c.api.open_read = v; },
       [](const Config& c) { return std::string(c.api.open_read ? "true" : "false"); },
       "the live watch and health readable without the token from any address; false: from loopback only"},
      {"tls.cert", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.tls.cert = v; },
       [](const Config& c) { return quote(c.tls.cert); },
       "PEM certificate for HTTPS and WSS on the same port as HTTP; empty (or tls.key empty): plain HTTP only"},
      {"tls.key", Kind::string, 0, 0, {}, [](Config& c, const json& v) { c.tls.key = v; },
       [](const Config& c) { return quote(c.tls.key); }, "PEM private key of tls.cert, readable by physiod only"},
  };
  return kFields;
}

const Field* find_field(std::string_view key) {
  for (const Field& f : fields())
    if (f.key == key) return &f;
  return nullptr;
}

bool is_section(std::string_view key) {
  for (const Field& f : fields())
    if (f.key.size() > key.size() && f.key.starts_with(key) && f.key[key.size()] == '.') return true;
  return false;
}

std::string type_name(const json& v) {
  if (v.is_number_integer() || v.is_number_unsigned()) return "integer " + api::json_text(v);
  if (v.is_number_float()) return "number " + api::json_text(v);
  if (v.is_string()) return "string " + api::json_text(v);
  return std::string(v.type_name()) + (v.is_boolean() ? " " + api::json_text(v) : "");
}

std::string check(const Field& f, const json& v) {
  const std::string key(f.key);
  switch (f.kind) {
    case Kind::boolean:
      if (!v.is_boolean()) return "key '" + key + "': expected true or false, got " + type_name(v);
      return {};
    case Kind::integer: {
      if (!v.is_number_integer() && !v.is_number_unsigned())
        return "key '" + key + "': expected an integer, got " + type_name(v);
      const double x = v.get<double>();
      if (x < f.min || x > f.max) {
        std::ostringstream m;
        m.precision(std::numeric_limits<double>::digits10);
        m << "key '" << key << "': " << api::json_text(v) << " is out of range [" << f.min << ", " << f.max << "]";
        return m.str();
      }
      return {};
    }
    case Kind::string: {
      if (!v.is_string()) return "key '" + key + "': expected a string, got " + type_name(v);
      if (f.choices.empty()) return {};
      for (std::string_view c : f.choices)
        if (v.get<std::string>() == c) return {};
      std::string list;
      for (std::string_view c : f.choices) list += (list.empty() ? "" : ", ") + std::string(c);
      return "key '" + key + "': " + api::json_text(v) + " is not one of " + list;
    }
  }
  return {};
}

std::string apply(const json& obj, const std::string& prefix, Config& c) {
  for (const auto& [name, value] : obj.items()) {
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    if (is_section(key)) {
      if (!value.is_object()) return "key '" + key + "': expected an object, got " + type_name(value);
      if (std::string e = apply(value, key, c); !e.empty()) return e;
      continue;
    }
    const Field* f = find_field(key);
    if (!f) return "unknown key '" + key + "'";
    if (std::string e = check(*f, value); !e.empty()) return e;
    if (f->validate)
      if (std::string e = f->validate(value); !e.empty()) return "key '" + key + "': " + e;
    f->set(c, value);
  }
  return {};
}

}  // namespace

ConfigResult config_from_json(const json& j) {
  if (!j.is_object()) return {std::nullopt, "the configuration must be a JSON object, got " + type_name(j)};
  Config c;
  if (std::string e = apply(j, "", c); !e.empty()) return {std::nullopt, e};
  return {c, {}};
}

ConfigResult load_config(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return {std::nullopt, "cannot read " + path.string()};
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  auto parsed = api::parse_json(text);
  if (const std::string* error = std::get_if<std::string>(&parsed))
    return {std::nullopt, path.string() + ": not valid JSON: " + *error};
  ConfigResult r = config_from_json(std::get<json>(parsed));
  if (!r.config) r.error = path.string() + ": " + r.error;
  return r;
}

std::vector<std::string> changed_keys(const Config& before, const Config& after) {
  std::vector<std::string> out;
  for (const Field& f : fields())
    if (f.show(before) != f.show(after)) out.emplace_back(f.key);
  return out;
}

bool applies_without_restart(std::string_view key) {
  return key == "log_level" || key == "store.imu_retention_days" || key == "api.token" || key == "api.open_read";
}

std::string config_reference() {
  const Config defaults;
  std::string out;
  for (const Field& f : fields()) {
    out += "  " + std::string(f.key) + " = " + f.show(defaults) + "\n      " + std::string(f.doc) + "\n";
  }
  return out;
}

}  // namespace physiod::daemon
