// A running physiod seen from outside, for integration tests: its URL from the "dashboard
// at" line it logs, and one device's entry of GET /api/v1/health (read with the real
// `physio health` client), polled until a condition holds; its API token, and REST requests
// sent with it.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/process.h"
#include "tests/support/raw_http.h"

namespace physiod::test {

// The API token physiod made in its state folder (the first line of the file 'token').
std::string daemon_token(const std::filesystem::path& state_folder);

// REST requests with the token (Authorization: Bearer), one connection each, 10 s at most.
class TokenApi {
 public:
  TokenApi(int port, const std::string& token) : port_(port), authorization_("Bearer " + token) {}
  RawReply operator()(const std::string& method, const std::string& target, const std::string& body = {}) const;

 private:
  int port_;
  std::string authorization_;
};

// "http://127.0.0.1:PORT/", or empty when the daemon did not say within 20 s.
std::string daemon_url(Process& daemon);

// The health entry of device `name` ("imu", "gas"); null when the daemon did not answer.
nlohmann::json device_health(const std::string& url, const std::string& name);

// device_health() every 200 ms until `done` holds for it or `timeout` passes; the last
// entry read.
nlohmann::json wait_for_device(const std::string& url, const std::string& name, std::chrono::milliseconds timeout,
                               const std::function<bool(const nlohmann::json&)>& done);

// The JSON a `physio session` command printed; null when it printed none.
nlohmann::json session_json(const RunResult& r);

// `physio session status ID` every 200 ms until `done` holds for its JSON or `timeout`
// passes; the last JSON read. `db`: the daemon's database, whose folder holds the API
// token physio sends.
nlohmann::json wait_for_session(const std::string& url, const std::filesystem::path& db, int id, std::chrono::milliseconds timeout,
                                const std::function<bool(const nlohmann::json&)>& done);

}  // namespace physiod::test
