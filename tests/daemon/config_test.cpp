// Configuration validation: defaults, overrides, and one clear message per error.
#include "daemon/config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "daemon/command_line.h"
#include "daemon/endpoint.h"

namespace physiod::daemon {
namespace {

using nlohmann::json;

TEST(Config, EmptyObjectGivesTheDocumentedDefaults) {
  const ConfigResult r = config_from_json(json::object());
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_EQ(r.config->listen, "127.0.0.1:8080");
  EXPECT_FALSE(r.config->simulate);
  EXPECT_EQ(r.config->http_body_limit_bytes, 1u << 20);
  EXPECT_EQ(r.config->imu.i2c_address, 0x68);
}

TEST(Config, NestedValuesAreApplied) {
  const ConfigResult r = config_from_json(json::parse(R"({"simulate": true, "gas": {"baud": 9600}, "log_level": "debug"})"));
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_TRUE(r.config->simulate);
  EXPECT_EQ(r.config->gas.baud, 9600);
  EXPECT_EQ(r.config->log_level, "debug");
}

struct BadCase {
  const char* json;
  const char* message;
};

TEST(Config, ErrorsNameTheKey) {
  const BadCase cases[] = {
      {R"({"listne": "x"})", "unknown key 'listne'"},
      {R"({"gas": {"bauds": 1}})", "unknown key 'gas.bauds'"},
      {R"({"simulate": "yes"})", "key 'simulate': expected true or false, got string \"yes\""},
      {R"({"gas": {"baud": 12.5}})", "key 'gas.baud': expected an integer, got number 12.5"},
      {R"({"gas": {"baud": 5}})", "key 'gas.baud': 5 is out of range [1200, 4000000]"},
      {R"({"gas": 3})", "key 'gas': expected an object, got integer 3"},
      {R"({"log_level": "loud"})", "key 'log_level': \"loud\" is not one of error, warning, info, debug"},
      {R"({"http": {"body_limit_bytes": 0}})", "key 'http.body_limit_bytes': 0 is out of range"},
      {R"([1, 2])", "must be a JSON object"},
      {R"({"api": {"token": "short"}})", "key 'api.token': a token has 16 to 256 characters (this one 5)"},
      {R"({"api": {"token": "0123456789abcdef 0"}})", "key 'api.token': a token holds only letters, digits"},
      {R"({"api": {"open_read": 1}})", "key 'api.open_read': expected true or false"},
  };
  for (const BadCase& c : cases) {
    const ConfigResult r = config_from_json(json::parse(c.json));
    EXPECT_FALSE(r.config) << c.json;
    EXPECT_NE(r.error.find(c.message), std::string::npos) << c.json << " -> " << r.error;
  }
}

TEST(Config, TheApiTokenAndOpenReadApplyWithoutARestart) {
  const ConfigResult r = config_from_json(json::parse(R"({"api": {"token": "0123456789abcdef0123", "open_read": true}})"));
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_EQ(r.config->api.token, "0123456789abcdef0123");
  EXPECT_TRUE(r.config->api.open_read);
  EXPECT_EQ(changed_keys(Config{}, *r.config), (std::vector<std::string>{"api.token", "api.open_read"}));
  EXPECT_TRUE(applies_without_restart("api.token"));
  EXPECT_TRUE(applies_without_restart("api.open_read"));
  EXPECT_FALSE(applies_without_restart("listen"));
  EXPECT_NE(config_reference().find("api.token = \"\""), std::string::npos);
  EXPECT_NE(config_reference().find("api.open_read = false"), std::string::npos);
}

TEST(Config, AFileThatIsNotJsonIsRefusedWithItsPathNeverThrown) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("physiod-config-" + std::to_string(::getpid()) + ".json");
  for (const char* text : {R"({"http": {"port": 4E4444}})", R"({"http": )"}) {
    std::ofstream(path) << text;
    const ConfigResult r = load_config(path);
    EXPECT_FALSE(r.config) << text;
    EXPECT_NE(r.error.find(path.string() + ": not valid JSON: "), std::string::npos) << r.error;
  }
  std::filesystem::remove(path);
}

TEST(Config, ReferenceListsEveryKeyWithItsDefault) {
  const std::string ref = config_reference();
  EXPECT_NE(ref.find("gas.baud = 115200"), std::string::npos);
  EXPECT_NE(ref.find("listen = \"127.0.0.1:8080\""), std::string::npos);
}

TEST(CommandLine, ParsesOptionsAndRefusesUnknownOnes) {
  auto r = parse_command_line({"physiod", "--db", "x.db", "--listen=127.0.0.1:0", "--simulate"});
  ASSERT_TRUE(r.args) << r.error;
  EXPECT_EQ(*r.args->database, "x.db");
  EXPECT_EQ(*r.args->listen, "127.0.0.1:0");
  EXPECT_TRUE(r.args->simulate);
  EXPECT_FALSE(parse_command_line({"physiod", "--frobnicate"}).args);
  EXPECT_FALSE(parse_command_line({"physiod", "--db"}).args);
  EXPECT_FALSE(parse_command_line({"physiod", "--simulate=1"}).args);
}

// The simulation's options: a speed from 1 to 100, a truth file, a bus drop AT:FOR; each
// refused with its own message when malformed.
TEST(CommandLine, SimulationOptions) {
  auto r = parse_command_line({"physiod", "--simulate", "--speed", "20", "--simulate-truth=t.ndjson",
                               "--simulate-bus-drop", "300:3.5"});
  ASSERT_TRUE(r.args) << r.error;
  EXPECT_EQ(r.args->speed, 20.0);
  EXPECT_EQ(*r.args->simulate_truth, "t.ndjson");
  ASSERT_TRUE(r.args->simulate_bus_drop);
  EXPECT_EQ(r.args->simulate_bus_drop->first, 300.0);
  EXPECT_EQ(r.args->simulate_bus_drop->second, 3.5);
  EXPECT_EQ(parse_command_line({"physiod"}).args->speed, 1.0);
  for (const char* bad : {"0.5", "101", "fast", "20x", "nan"}) {
    r = parse_command_line({"physiod", "--speed", bad});
    EXPECT_FALSE(r.args) << bad;
    EXPECT_NE(r.error.find("--speed"), std::string::npos) << r.error;
  }
  for (const char* bad : {"300", "300:", ":3", "300:0", "-1:3", "a:b", "300:3:4"}) {
    r = parse_command_line({"physiod", "--simulate-bus-drop", bad});
    EXPECT_FALSE(r.args) << bad;
    EXPECT_NE(r.error.find("AT:FOR"), std::string::npos) << r.error;
  }
}

TEST(Endpoint, ParsesHostPort) {
  EXPECT_EQ(parse_endpoint("127.0.0.1:8080")->port(), 8080);
  EXPECT_TRUE(parse_endpoint("[::1]:0")->address().is_v6());
  EXPECT_EQ(parse_endpoint("localhost:1")->address().to_string(), "127.0.0.1");
  EXPECT_FALSE(parse_endpoint("127.0.0.1"));
  EXPECT_FALSE(parse_endpoint("127.0.0.1:70000"));
  EXPECT_FALSE(parse_endpoint("nohost.example:80"));
  EXPECT_EQ(url_for(*parse_endpoint("0.0.0.0:80")), "http://127.0.0.1:80/");
}

}  // namespace
}  // namespace physiod::daemon
