// physiod run once inside the sandbox systemd/physiod.service sets, reproduced without systemd
// by tests/sandbox/unit_sandbox.cpp (its header lists what it reproduces and what not): in the
// strict mode, where any system call outside the unit's allow-list kills the process, physiod
// reads the gas analyser on a pseudo-terminal (physio simulate gas, outside the sandbox: the
// pty is the device), writes its database in the one writable folder and serves its health.
// And the sandbox holds: a write outside ReadWritePaths= fails, a denied call kills (strict)
// or fails with the unit's SystemCallErrorNumber= (as the unit).
//
// Needs root (namespaces, mounts; the harness then drops to `nobody`): skipped otherwise.
// The state folder lives in /run, not in /tmp, which PrivateTmp= replaces inside the sandbox.
#include <grp.h>
#include <gtest/gtest.h>
#include <pwd.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/raw_http.h"
#include "tests/support/sqlite_rows.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

namespace fs = std::filesystem;
using std::chrono::seconds;

const std::string kUnit = std::string(PHYSIOD_SOURCE_DIR) + "/systemd/physiod.service";
// The unit's User=physiod does not exist on a build machine: the harness runs as nobody.
const char* const kUser = "nobody";

// A folder in /run owned by the sandbox's user, mode 0700 as StateDirectoryMode= makes it;
// removed afterwards.
class StateDir {
 public:
  StateDir() {
    std::string tmpl = "/run/physiod-sandbox-XXXXXX";
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp in /run failed");
    path_ = tmpl;
    const passwd* pw = ::getpwnam(kUser);
    if (!pw || ::chown(path_.c_str(), pw->pw_uid, pw->pw_gid) != 0) throw std::runtime_error("chown " + tmpl);
  }
  ~StateDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  StateDir(const StateDir&) = delete;
  StateDir& operator=(const StateDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const fs::path& p) const { return path_ / p; }

 private:
  fs::path path_;
};

std::vector<std::string> sandboxed(bool strict, const StateDir& state, const std::vector<std::string>& command) {
  std::vector<std::string> argv{UNIT_SANDBOX_BIN, "--unit", kUnit, "--user", kUser, "--read-write", state.path().string()};
  if (strict) argv.push_back("--strict");
  argv.push_back("--");
  argv.insert(argv.end(), command.begin(), command.end());
  return argv;
}

// The figure `re` (one number group) of the harness's summary line; -1 when absent.
long figure(const std::string& summary, const std::string& re) {
  std::smatch m;
  return std::regex_search(summary, m, std::regex(re)) ? std::stol(m[1]) : -1;
}

// "...; N breaths, ..." of the gas analyser's health detail; -1 when absent.
long breaths_in(const nlohmann::json& gas) {
  if (!gas.is_object()) return -1;
  const std::string detail = gas["detail"];
  return figure(detail, R"(; (\d+) breaths)");
}

#define SKIP_UNLESS_ROOT() \
  if (::geteuid() != 0) GTEST_SKIP() << "the sandbox needs root (namespaces, mounts), then drops to " << kUser

TEST(UnitSandbox, PhysiodReadsAPtyStoresBreathsAndServesUnderTheStrictFilter) {
  SKIP_UNLESS_ROOT();
  StateDir state;
  const fs::path link = state / "ttyGAS";  // as /dev/serial/by-id/... would be
  // 20 times real time: a breath every 0.1 to 0.2 s; its 600 session seconds (30 s) outlast the test.
  Process sim({PHYSIO_BIN, "simulate", "gas", "--link", link.string(), "--rate", "20", "--seed", "1", "--seconds", "600"});
  const auto until = std::chrono::steady_clock::now() + seconds(5);
  while (!fs::is_symlink(link) && std::chrono::steady_clock::now() < until) usleep(20000);
  ASSERT_TRUE(fs::is_symlink(link)) << sim.output();
  // The slave as udev gives a USB serial port (root:dialout 0660), which the unit's
  // SupplementaryGroups=dialout opens; grantpt(3) left it the simulator's, 0620.
  const fs::path slave = fs::read_symlink(link);
  const group* dialout = ::getgrnam("dialout");
  ASSERT_NE(dialout, nullptr);
  ASSERT_EQ(::chown(slave.c_str(), 0, dialout->gr_gid), 0) << slave;
  ASSERT_EQ(::chmod(slave.c_str(), 0660), 0) << slave;

  // Hardware mode (simulate=false): the gas analyser is the pty, the IMU's bus is absent,
  // which physiod reports and retries while it serves.
  const fs::path config = state / "physiod.json";
  write_file(config, nlohmann::json{{"gas", {{"port", link.string()}, {"baud", 115200}}},
                                    {"imu", {{"i2c_bus", (state / "i2c-absent").string()}}}}
                         .dump());
  const fs::path db = state / "physiod.db";
  // The binary as the package installs it, outside /tmp: a build tree under /tmp (a
  // checkout there) is hidden by the sandbox's private /tmp, as it would be from the unit.
  const fs::path physiod = state / "physiod";
  fs::copy_file(PHYSIOD_BIN, physiod);
  fs::permissions(physiod, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                               fs::perms::others_read | fs::perms::others_exec);
  Process daemon(sandboxed(true, state, {physiod.string(), "--config", config.string(), "--db", db.string(), "--listen", "127.0.0.1:0"}));
  const auto summary = daemon.wait_for_line("unit_sandbox:", seconds(20));
  ASSERT_TRUE(summary) << daemon.output();
  std::printf("%s\n", summary->c_str());
  const long allowed = figure(*summary, R"((\d+) syscalls allowed)");
  const long skipped = figure(*summary, R"((\d+) names skipped)");
  EXPECT_NE(summary->find("seccomp strict"), std::string::npos) << *summary;
  EXPECT_NE(summary->find("otherwise kill"), std::string::npos) << *summary;
  // @system-service less @privileged and @resources is some hundreds of calls on x86-64
  // (systemd 252: 276); far fewer would mean the groups were not expanded.
  EXPECT_GT(allowed, 100) << *summary;

  std::string url = daemon_url(daemon);
  ASSERT_FALSE(url.empty()) << daemon.output();
  const nlohmann::json gas = wait_for_device(url, "gas", seconds(15), [](const nlohmann::json& d) { return breaths_in(d) > 0; });
  EXPECT_EQ(gas["source"], "hardware") << gas.dump();
  EXPECT_EQ(gas["state"], "streaming") << gas.dump();
  EXPECT_GT(breaths_in(gas), 0) << gas.dump();
  const nlohmann::json imu = device_health(url, "imu");
  EXPECT_EQ(imu["state"], "reconnecting") << imu.dump();

  const int port = static_cast<int>(figure(url, R"(:(\d+)/)"));
  const RawReply health = raw_get(port, "/api/v1/health");
  EXPECT_EQ(health.status, 200) << health.headers;
  const nlohmann::json h = nlohmann::json::parse(health.body, nullptr, false);
  ASSERT_FALSE(h.is_discarded()) << health.body;
  EXPECT_EQ(h["status"], "ok") << health.body;
  EXPECT_EQ(h["database"]["state"], "open") << health.body;
  EXPECT_EQ(h["database"]["integrity"], "ok") << health.body;
  std::printf("[ measured ] health %d: status %s, gas %s (%s), imu %s\n", health.status, h["status"].dump().c_str(),
              gas["state"].dump().c_str(), gas["detail"].get<std::string>().c_str(), imu["state"].dump().c_str());

  // A session: its breaths are stored, in the only folder the sandbox leaves writable.
  url.pop_back();  // no trailing '/'
  // physio reads the API token from the state folder (--db: the token file beside it).
  RunResult r = run({PHYSIO_BIN, "session", "start", "--name", "Ann", "--age", "30", "--url", url, "--db", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err << daemon.output();
  const nlohmann::json s = wait_for_session(url, db, 1, seconds(15), [](const nlohmann::json& j) {
    return j.is_object() && j["stored"]["breaths"].get<long>() >= 10;
  });
  EXPECT_GE(s["stored"]["breaths"].get<long>(), 10) << s.dump();
  r = run({PHYSIO_BIN, "session", "stop", "1", "--url", url, "--db", db.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err << daemon.output();
  // The answer comes before the store's commit (once a second): the stop is waited for in
  // the file, so that the check below reads it before the SIGTERM (whose drain would store
  // it too: PhysiodSession.AStopAnsweredJustBeforeSigtermIsStored).
  const auto committed = std::chrono::steady_clock::now() + seconds(5);
  while (query(db, "SELECT state FROM sessions WHERE id = 1") != std::vector<std::string>{"stopped"} &&
         std::chrono::steady_clock::now() < committed)
    usleep(100000);

  // A clean stop: a denied call would have ended it with SIGSYS (128 + 31).
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(seconds(5)), 0) << daemon.output();
  EXPECT_NE(daemon.output().find("stopped, database closed"), std::string::npos) << daemon.output();

  const std::vector<std::string> stored = query(db, "SELECT count(*), max(t_s) FROM breaths WHERE session_id = 1");
  ASSERT_EQ(stored.size(), 2u);
  EXPECT_GE(std::stol(stored[0]), 10);
  EXPECT_EQ(query(db, "SELECT state FROM sessions WHERE id = 1"), std::vector<std::string>{"stopped"});
  struct stat st {};
  ASSERT_EQ(::stat(db.c_str(), &st), 0);
  EXPECT_EQ(st.st_uid, ::getpwnam(kUser)->pw_uid);
  EXPECT_EQ(st.st_mode & 0777, 0600u) << "UMask=0077";
  std::printf("[ measured ] %ld syscalls allowed, %ld names skipped; %s breaths stored (last at %s s), database %lld bytes\n",
              allowed, skipped, stored[0].c_str(), stored[1].c_str(), static_cast<long long>(st.st_size));
  sim.signal(SIGTERM);
  sim.wait(seconds(3));
}

TEST(UnitSandbox, OnlyTheReadWritePathsAndAPrivateTmpAreWritable) {
  SKIP_UNLESS_ROOT();
  StateDir state, outside;  // both the sandbox user's: only the file system's mode stops a write
  const std::string probe = "unit-sandbox-probe-" + std::to_string(::getpid());
  const std::string script = "touch /etc/" + probe + "; echo etc=$?; touch " + (outside / "x").string() +
                             "; echo outside=$?; touch " + (state / "x").string() + "; echo state=$?; touch /tmp/" +
                             probe + "; echo tmp=$?; ls /root; echo root=$?";
  const RunResult r = run(sandboxed(true, state, {"/bin/sh", "-c", script}));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("etc=1"), std::string::npos) << r.out << r.err;
  EXPECT_NE(r.out.find("outside=1"), std::string::npos) << r.out << r.err;
  EXPECT_NE(r.out.find("state=0"), std::string::npos) << r.out << r.err;
  EXPECT_NE(r.out.find("tmp=0"), std::string::npos) << r.out << r.err;
  EXPECT_EQ(r.out.find("root=0"), std::string::npos) << r.out << r.err;
  // Refused as the mount's, not as the user's (nobody owns `outside`): ProtectSystem=strict.
  EXPECT_NE(r.err.find("cannot touch '" + (outside / "x").string() + "': Read-only file system"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists("/etc/" + probe));
  EXPECT_FALSE(fs::exists(outside / "x"));
  EXPECT_TRUE(fs::exists(state / "x"));
  EXPECT_FALSE(fs::exists("/tmp/" + probe)) << "PrivateTmp=: the sandbox's /tmp is its own";
}

TEST(UnitSandbox, ADeniedCallKillsInStrictModeAndFailsWithTheUnitsErrnoOtherwise) {
  SKIP_UNLESS_ROOT();
  // swapoff(2): in @privileged, which the unit takes out of @system-service. socket(2) of
  // AF_NETLINK: outside RestrictAddressFamilies=, which systemd answers with EAFNOSUPPORT.
  const struct {
    const char* call;
    const char* as_the_unit;
  } denied[] = {{"swapoff", "swapoff returned -1 (EPERM)"}, {"netlink", "socket(AF_NETLINK) returned -1 (EAFNOSUPPORT)"}};
  for (const auto& d : denied) {
    RunResult r = run({UNIT_SANDBOX_BIN, "--unit", kUnit, "--user", kUser, "--strict", "--call-denied", d.call});
    EXPECT_EQ(r.exit_code, 128 + SIGSYS) << d.call << ": " << r.err;  // SCMP_ACT_KILL_PROCESS: SIGSYS, seccomp(2)
    EXPECT_EQ(r.err.find(" returned "), std::string::npos) << r.err;
    r = run({UNIT_SANDBOX_BIN, "--unit", kUnit, "--user", kUser, "--call-denied", d.call});
    EXPECT_EQ(r.exit_code, 0) << d.call << ": " << r.err;
    EXPECT_NE(r.err.find(d.as_the_unit), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace physiod::test
