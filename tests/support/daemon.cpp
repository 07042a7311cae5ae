// A running physiod seen from outside (see daemon.h).
#include "tests/support/daemon.h"

#include <unistd.h>

namespace physiod::test {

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

}  // namespace physiod::test
