// A running physiod seen from outside (see daemon.h).
#include "tests/support/daemon.h"

#include "tests/support/temp_dir.h"

#include <unistd.h>

namespace physiod::test {

std::string daemon_token(const std::filesystem::path& state_folder) {
  const std::string t = read_file(state_folder / "token");
  return t.substr(0, t.find('\n'));
}

RawReply TokenApi::operator()(const std::string& method, const std::string& target, const std::string& body) const {
  return raw_exchange(port_, request_bytes(method, target, authorization_, body), std::chrono::seconds(10));
}

std::string daemon_url(Process& daemon) {
  const auto line = daemon.wait_for_line("dashboard at", std::chrono::seconds(20));
  if (!line) return {};
  return line->substr(line->find("http://"));
}

nlohmann::json device_health(const std::string& url, const std::string& name) {
  const RunResult r = run({PHYSIO_BIN, "health", "--url", url});
  const nlohmann::json h = nlohmann::json::parse(r.out, nullptr, false);
  if (h.is_discarded() || !h.contains("devices")) return {};
  for (const nlohmann::json& d : h["devices"])
    if (d["name"] == name) return d;
  return {};
}

nlohmann::json wait_for_device(const std::string& url, const std::string& name, std::chrono::milliseconds timeout,
                               const std::function<bool(const nlohmann::json&)>& done) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  nlohmann::json d = device_health(url, name);
  while (!done(d) && std::chrono::steady_clock::now() < deadline) {
    usleep(200000);
    d = device_health(url, name);
  }
  return d;
}

nlohmann::json session_json(const RunResult& r) {
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
  return j.is_discarded() ? nlohmann::json() : j;
}

nlohmann::json wait_for_session(const std::string& url, const std::filesystem::path& db, int id, std::chrono::milliseconds timeout,
                                const std::function<bool(const nlohmann::json&)>& done) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  nlohmann::json j = session_json(run({PHYSIO_BIN, "session", "status", std::to_string(id), "--url", url, "--db", db.string()}));
  while (!(!j.is_null() && done(j)) && std::chrono::steady_clock::now() < deadline) {
    usleep(200000);
    j = session_json(run({PHYSIO_BIN, "session", "status", std::to_string(id), "--url", url, "--db", db.string()}));
  }
  return j;
}

}  // namespace physiod::test
