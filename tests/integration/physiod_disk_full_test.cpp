// Disk full under a running physiod (issue 14): its database on a real 3 MiB tmpfs mounted
// by the test (the tests run as root; skipped otherwise), a simulated session at 20 times
// real time, and the filesystem filled up by a file beside the database. Then: health says
// `disk full`, the watch's live frames keep flowing, everything committed before is still
// there and intact, and once the file is removed writing resumes with no breath lost
// (breaths and events wait in the writer's queue; raw IMU chunks are dropped first and
// counted, db/store_writer.h).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/sanitizers.h"
#include "tests/support/sqlite_rows.h"
#include "tests/support/temp_dir.h"
#include "tests/support/watch_client.h"

namespace physiod::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

json health_of(const std::string& url) {
  return json::parse(run({PHYSIO_BIN, "health", "--url", url}).out, nullptr, false);
}

// health every 200 ms until `done` holds for its store entry or `timeout` passes.
json wait_for_store(const std::string& url, std::chrono::milliseconds timeout, const std::function<bool(const json&)>& done) {
  json store;
  for (const auto end = Clock::now() + timeout; Clock::now() < end; std::this_thread::sleep_for(200ms)) {
    const json h = health_of(url);
    if (h.is_discarded() || !h.contains("store")) continue;
    store = h["store"];
    if (done(store)) break;
  }
  return store;
}

TEST(PhysiodDiskFull, LiveFramesFlowNothingCommittedIsLostAndWritingResumes) {
  TempDir dir;
  const fs::path mount_point = dir.path() / "tmpfs";
  fs::create_directory(mount_point);
  if (::mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=3m") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs (" << std::strerror(errno) << "): the disk-full test needs root";
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mount_point};
  const fs::path db = mount_point / "d.db";

  Process daemon({PHYSIOD_BIN, "--simulate", "--speed", kSanitized ? "5" : "20", "--db", db.string(), "--listen", "127.0.0.1:0"});
  std::string url = daemon_url(daemon);
  ASSERT_FALSE(url.empty()) << daemon.output();
  const int port = port_of(url);
  url.pop_back();
  ASSERT_EQ(run({PHYSIO_BIN, "session", "start", "--name", "Dee", "--age", "30", "--mass-kg", "70", "--url", url, "--db", db.string()}).exit_code, 0);
  json s = wait_for_session(url, db, 1, 20s, [](const json& j) { return j["stored"]["breaths"] >= 3; });
  ASSERT_GE(s["stored"]["breaths"].get<int>(), 3) << s.dump();

  // Fill the filesystem.
  const fs::path filler = mount_point / "filler";
  {
    std::ofstream out(filler, std::ios::binary);
    const std::string block(64 * 1024, 'x');
    while (out.write(block.data(), static_cast<std::streamsize>(block.size())) && out.flush()) {
    }
  }
  json store = wait_for_store(url, 30s, [](const json& st) { return st["disk_full"] == true; });
  ASSERT_EQ(store["disk_full"], true) << store.dump() << daemon.output();
  const long long committed = store["last_committed_seq"].get<long long>();
  const long long rows = session_rows_up_to(db, 1, committed);
  EXPECT_EQ(query(db, "PRAGMA integrity_check"), (std::vector<std::string>{"ok"}));

  // The session goes on live while nothing can be written.
  WatchClient watch(port);
  const std::vector<json> frames = watch.read_for(3000ms);
  int imu = 0, breaths = 0;
  for (const json& f : frames) {
    imu += f.is_object() && f["class"] == "imu";
    breaths += f.is_object() && f["class"] == "breath";
  }
  EXPECT_GT(imu, 10);
  EXPECT_GT(breaths, 3) << "3 s at 5 or 20 times real time is 15 or 60 session seconds of breathing";
  watch.close();
  EXPECT_EQ(health_of(url)["store"]["disk_full"], true);

  // Space comes back: writing resumes, and the breaths of the full spell are stored.
  fs::remove(filler);
  store = wait_for_store(url, 30s, [committed](const json& st) {
    return st["disk_full"] == false && st["last_committed_seq"].get<long long>() > committed;
  });
  EXPECT_EQ(store["disk_full"], false) << store.dump();
  EXPECT_GT(store["last_committed_seq"].get<long long>(), committed);
  ASSERT_EQ(run({PHYSIO_BIN, "session", "stop", "1", "--url", url, "--db", db.string()}).exit_code, 0);
  s = wait_for_session(url, db, 1, 30s, [](const json& j) { return j["state"] == "stopped"; });
  EXPECT_EQ(s["state"], "stopped") << s.dump();
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(10s), 0) << daemon.output();

  EXPECT_EQ(query(db, "PRAGMA integrity_check"), (std::vector<std::string>{"ok"}));
  EXPECT_EQ(session_rows_up_to(db, 1, committed), rows) << "rows committed before the disk filled";
  // No breath lost: the analyser's breaths are 2-4 s apart, so no gap in the stored ones
  // is longer than 4 s (to the printed 0.01 s).
  const auto gaps = query(db, "SELECT MAX(d) FROM (SELECT analyser_t_s - LAG(analyser_t_s) OVER (ORDER BY seq) AS d "
                              "FROM breaths WHERE session_id = 1)");
  ASSERT_FALSE(gaps.empty());
  EXPECT_LE(std::stod(gaps[0]), 4.01);
  const auto dropped = store["dropped_imu_chunks"].get<long long>();
  std::printf("[ measured ] disk full at seq %lld (%lld rows kept); %d IMU and %d breath frames in 3 s while full; "
              "writing resumed, %lld IMU chunks dropped, longest breath gap %s s\n",
              committed, rows, imu, breaths, dropped, gaps[0].c_str());
}

}  // namespace
}  // namespace physiod::test
