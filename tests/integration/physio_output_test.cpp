// Where physio writes its outputs (daemon/cli/text_file.h), as Unix tools do: '-' is
// stdout; a regular file is replaced atomically (a symbolic link kept, its target
// replaced, the mode kept); a character device or a FIFO is written in place and stays
// what it was. The character device is made by the test in its own folder (mknod of the
// null device's numbers, 1:3), never the machine's /dev/null. And `physio COMMAND --help`
// says what `physio help COMMAND` says.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <cmath>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/support/process.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

namespace fs = std::filesystem;

// A step input and a first-order response, 300 s at 1 Hz: enough for a small FIR fit.
std::string step_csv() {
  std::ostringstream s;
  s << "t,phase,vo2_ml_min\n";
  double v = 500.0;
  for (int t = 0; t < 300; ++t) {
    const int phase = (t / 60) % 2 == 1 ? 2 : 0;
    v += (500.0 + 600.0 * (phase == 2) - v) / 30.0;
    s << t << ',' << phase << ',' << v + 5.0 * std::sin(0.7 * t) << '\n';
  }
  return s.str();
}

RunResult fit_to(const TempDir& dir, const std::string& out) {
  return run({PHYSIO_BIN, "fit", "--csv", (dir / "in.csv").string(), "--input", "phase", "--output", "vo2_ml_min",
              "--order", "40", "--json", out});
}

TEST(PhysioOutput, ACharacterDeviceIsWrittenInPlaceNotReplaced) {
  TempDir dir;
  write_file(dir / "in.csv", step_csv());
  const fs::path null = dir / "null";
  if (::mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0)
    GTEST_SKIP() << "mknod needs CAP_MKNOD (root, as on the gateway and in CI): " << std::strerror(errno);
  const RunResult r = fit_to(dir, null.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::stat(null.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "still a character device, not a regular file";
  EXPECT_EQ(major(st.st_rdev), 1u);
  EXPECT_EQ(minor(st.st_rdev), 3u);
  for (const fs::directory_entry& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << "no temporary file left: " << e.path();
}

TEST(PhysioOutput, AFifoGetsTheOutputAndStaysAFifo) {
  TempDir dir;
  write_file(dir / "in.csv", step_csv());
  const fs::path fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  std::future<std::string> reader = std::async(std::launch::async, [&] {
    std::ifstream in(fifo);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  });
  const RunResult r = fit_to(dir, fifo.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json model = nlohmann::json::parse(reader.get());
  EXPECT_EQ(model["kind"], "fir");
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST(PhysioOutput, ARegularFileBehindALinkIsReplacedKeepingTheLinkAndTheMode) {
  TempDir dir;
  write_file(dir / "in.csv", step_csv());
  write_file(dir / "model.json", "old");
  ::chmod((dir / "model.json").c_str(), 0640);
  fs::create_symlink("model.json", dir / "latest.json");
  const RunResult r = fit_to(dir, (dir / "latest.json").string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "latest.json")) << "the link is kept";
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "model.json"))["kind"], "fir") << "its target replaced";
  EXPECT_EQ(fs::status(dir / "model.json").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  // '-' is stdout.
  const RunResult s = fit_to(dir, "-");
  EXPECT_EQ(s.exit_code, 0) << s.err;
  EXPECT_EQ(nlohmann::json::parse(s.out)["kind"], "fir");
  // A folder is refused, and left as it was.
  fs::create_directory(dir / "folder");
  const RunResult f = fit_to(dir, (dir / "folder").string());
  EXPECT_EQ(f.exit_code, 1);
  EXPECT_NE(f.err.find("is a directory"), std::string::npos) << f.err;
  EXPECT_TRUE(fs::is_empty(dir / "folder"));
}

TEST(PhysioHelp, CommandDashDashHelpSaysWhatHelpCommandSays) {
  for (const std::string command : {"fit", "import", "kinetics", "phase", "calibrate", "wmm"}) {
    const RunResult a = run({PHYSIO_BIN, "help", command});
    const RunResult b = run({PHYSIO_BIN, command, "--help"});
    const RunResult c = run({PHYSIO_BIN, command, "-h"});
    EXPECT_EQ(a.exit_code, 0) << command << ": " << a.err;
    EXPECT_NE(a.out.find("usage: physio " + command), std::string::npos) << a.out;
    EXPECT_EQ(b.exit_code, 0) << command << ": " << b.err;
    EXPECT_EQ(b.out, a.out) << command;
    EXPECT_EQ(c.out, a.out) << command;
  }
  const RunResult none = run({PHYSIO_BIN, "help", "nosuch"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("no command 'nosuch'"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace physiod::test
