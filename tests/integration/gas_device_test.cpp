// The gas analyser through real pseudo-terminals and the real termios driver:
//  - replays of the recorded streams in tests/regress/*.log against their expected JSON
//    in *.chk (gpsd-style regression tests). Regenerate the .chk files after a deliberate
//    change with: scripts/regress-regenerate (PHYSIOD_REGENERATE=1 for this suite);
//  - unplugging: the writer closes, a new pty appears behind the same symlink;
//  - a device missing at start; physio simulate gas read by physio gas-read.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/gas_json.h"
#include "drivers/gas/gas_reader.h"
#include "drivers/serial/termios_port.h"
#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/pty.h"
#include "tests/support/temp_dir.h"

namespace physiod {
namespace {

namespace fs = std::filesystem;
using drivers::DeviceState;
using drivers::gas::GasEvent;
using drivers::gas::GasReader;
using drivers::gas::GasReaderOptions;
using Clock = std::chrono::steady_clock;

GasReader make_reader(const std::string& path) {
  GasReaderOptions o;
  o.port.path = path;
  drivers::gas::GasReaderCreated c = GasReader::create(o, drivers::serial::open_termios_port);
  EXPECT_TRUE(c.reader) << c.message;
  return std::move(*c.reader);
}

// Polls until `done` holds or the timeout passes; appends every event to `events`.
template <class Done>
bool poll_until(GasReader& r, std::vector<GasEvent>& events, std::chrono::milliseconds timeout, Done done) {
  const auto deadline = Clock::now() + timeout;
  while (!done()) {
    if (Clock::now() > deadline) return false;
    for (GasEvent& e : r.poll(std::chrono::milliseconds(20))) events.push_back(std::move(e));
  }
  return true;
}

// The log without its leading "#" comment lines (name, source, date).
std::string stream_of(const std::string& log) {
  std::size_t pos = 0;
  while (pos < log.size() && log[pos] == '#') {
    const std::size_t nl = log.find('\n', pos);
    pos = nl == std::string::npos ? log.size() : nl + 1;
  }
  return log.substr(pos);
}

// The replay's output: the JSON lines of every event except state changes (they name the
// pty, which differs per run) and warnings (their grouping depends on read sizes), then
// the counters without the free-text message.
std::string replay(const std::string& stream, unsigned seed) {
  test::Pty pty;
  GasReader reader = make_reader(pty.slave_path());
  std::vector<GasEvent> events;
  EXPECT_TRUE(poll_until(reader, events, std::chrono::seconds(2), [&] { return reader.state() == DeviceState::streaming; }));
  std::mt19937 rng(seed);
  for (std::size_t i = 0; i < stream.size();) {
    const std::size_t n = std::min<std::size_t>(stream.size() - i, std::uniform_int_distribution<std::size_t>(1, 200)(rng));
    EXPECT_TRUE(pty.write(std::string_view(stream).substr(i, n)));
    i += n;
    for (GasEvent& e : reader.poll(std::chrono::milliseconds(0))) events.push_back(std::move(e));
  }
  EXPECT_TRUE(poll_until(reader, events, std::chrono::seconds(3),
                         [&] { return reader.counters().protocol.bytes >= stream.size(); }))
      << "the reader got " << reader.counters().protocol.bytes << " of " << stream.size() << " bytes";
  std::string out;
  for (const GasEvent& e : events) {
    if (e.kind == GasEvent::Kind::state || e.kind == GasEvent::Kind::warning) continue;
    out += daemon::gas_event_json(e, false).dump() + "\n";
  }
  nlohmann::json c = daemon::gas_counters_json(reader.counters(), reader.state());
  c.erase("message");
  out += c.dump() + "\n";
  return out;
}

TEST(GasReplay, RecordedStreamsGiveTheirCheckedOutput) {
  const fs::path dir = fs::path(PHYSIOD_SOURCE_DIR) / "tests" / "regress";
  const bool regenerate = std::getenv("PHYSIOD_REGENERATE") != nullptr;
  int replayed = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".log") continue;
    const std::string stream = stream_of(test::read_file(entry.path()));
    ASSERT_FALSE(stream.empty()) << entry.path();
    fs::path chk = entry.path();
    chk.replace_extension(".chk");
    // The same output whatever the read sizes: two replays with different chunkings.
    const std::string got = replay(stream, 1), again = replay(stream, 2);
    EXPECT_EQ(got, again) << entry.path() << ": the output depends on how the stream was split";
    if (regenerate) {
      test::write_file(chk, got);
      std::printf("[ regenerated ] %s\n", chk.c_str());
    } else {
      ASSERT_TRUE(fs::exists(chk)) << chk << " missing: run scripts/regress-regenerate";
      EXPECT_EQ(got, test::read_file(chk)) << entry.path().filename() << " differs from " << chk.filename();
    }
    ++replayed;
  }
  EXPECT_GE(replayed, 3);
}

TEST(GasDevice, ReconnectsAfterAnUnplugAndLosesNoBreathWrittenAfterIt) {
  test::TempDir dir;
  const fs::path link = dir / "analyser";  // as /dev/serial/by-id/... would be
  auto first = std::make_unique<test::Pty>();
  fs::create_symlink(first->slave_path(), link);
  GasReader reader = make_reader(link.string());
  std::vector<GasEvent> events;
  ASSERT_TRUE(poll_until(reader, events, std::chrono::seconds(2), [&] { return reader.state() == DeviceState::streaming; }));
  ASSERT_TRUE(first->write("t,VO2,VCO2\r\n1,1000,800\r\n2,1010,810\r\n"));
  ASSERT_TRUE(poll_until(reader, events, std::chrono::seconds(2), [&] { return reader.counters().protocol.breaths == 2; }));

  // Unplug: the writer goes away; a new device appears behind the same name.
  first.reset();
  ASSERT_TRUE(poll_until(reader, events, std::chrono::seconds(2), [&] { return reader.state() == DeviceState::reconnecting; }));
  const auto unplugged = Clock::now();
  test::Pty second;
  const fs::path tmp = dir / "analyser.new";
  fs::create_symlink(second.slave_path(), tmp);
  fs::rename(tmp, link);
  ASSERT_TRUE(poll_until(reader, events, std::chrono::seconds(5), [&] { return reader.state() == DeviceState::streaming; }));
  const double reconnect_s = std::chrono::duration<double>(Clock::now() - unplugged).count();
  std::printf("[ measured ] back to streaming %.3f s after the unplug\n", reconnect_s);
  EXPECT_LT(reconnect_s, 2.0);
  EXPECT_EQ(reader.counters().reconnects, 1u);

  // Every complete breath written after the reconnection arrives (the header is kept: the
  // same analyser), and a partial line at the unplug does not glue onto the first one.
  std::string more;
  for (int k = 3; k < 53; ++k) more += std::to_string(k) + "," + std::to_string(1000 + k) + ",800\r\n";
  ASSERT_TRUE(second.write(more));
  ASSERT_TRUE(poll_until(reader, events, std::chrono::seconds(3), [&] { return reader.counters().protocol.breaths == 52; }));
  std::vector<double> t;
  for (const GasEvent& e : events)
    if (e.kind == GasEvent::Kind::breath) t.push_back(e.breath.t_s);
  ASSERT_EQ(t.size(), 52u);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_EQ(t[i], static_cast<double>(i + 1));
  int lost = 0;
  for (const GasEvent& e : events)
    if (e.kind == GasEvent::Kind::state && e.state == DeviceState::reconnecting) {
      ++lost;
      EXPECT_NE(e.message.find("retrying in 500 ms"), std::string::npos) << e.message;
    }
  EXPECT_EQ(lost, 1);
}

TEST(GasDevice, AMissingDeviceIsRetriedWithBackoffUntilItAppears) {
  test::TempDir dir;
  const fs::path link = dir / "analyser";
  GasReader reader = make_reader(link.string());
  std::vector<GasEvent> events;
  const auto start = Clock::now();
  ASSERT_TRUE(poll_until(reader, events, std::chrono::seconds(4), [&] { return reader.counters().open_failures >= 3; }));
  EXPECT_EQ(reader.state(), DeviceState::reconnecting);
  EXPECT_NE(reader.detail().find("No such file or directory"), std::string::npos) << reader.detail();
  // Backoff 0.5 s, 1 s, ...: three failures take at least 1.5 s.
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - start).count(), 1.4);
  test::Pty pty;
  fs::create_symlink(pty.slave_path(), link);
  ASSERT_TRUE(poll_until(reader, events, std::chrono::seconds(6), [&] { return reader.state() == DeviceState::streaming; }));
  EXPECT_EQ(reader.counters().reconnects, 0u);  // the first successful open is not a reconnect
}

TEST(GasDevice, BadOptionsAreRefusedWithAReason) {
  GasReaderOptions o;
  o.port.path = "/dev/null";
  o.protocol = "nonesuch";
  EXPECT_NE(GasReader::create(o, drivers::serial::open_termios_port).message.find("unknown protocol"), std::string::npos);
  o.protocol = "breath-csv";
  o.port.baud = 12345;
  drivers::gas::GasReaderCreated c = GasReader::create(o, drivers::serial::open_termios_port);
  ASSERT_TRUE(c.reader);
  std::vector<GasEvent> events = c.reader->poll(std::chrono::milliseconds(10));
  EXPECT_NE(c.reader->detail().find("not a standard rate"), std::string::npos) << c.reader->detail();
  o.port.baud = 115200;  // /dev/null is no terminal
  drivers::gas::GasReaderCreated d = GasReader::create(o, drivers::serial::open_termios_port);
  d.reader->poll(std::chrono::milliseconds(10));
  EXPECT_NE(d.reader->detail().find("not a terminal"), std::string::npos) << d.reader->detail();
}

TEST(PhysioSimulateGas, IsReadByPhysioGasRead) {
  test::TempDir dir;
  const std::string link = (dir / "sim").string();
  test::Process sim({PHYSIO_BIN, "simulate", "gas", "--rate", "40", "--seed", "3", "--link", link, "--seconds", "30"});
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (!fs::exists(link) && Clock::now() < deadline) usleep(20000);
  ASSERT_TRUE(fs::exists(link));
  const test::RunResult r =
      test::run({PHYSIO_BIN, "gas-read", "--device", link, "--count", "12", "--seconds", "20", "--no-receive-time"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int breaths = 0;
  double last_t = -1.0;
  while (std::getline(lines, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j["class"] != "breath") continue;
    ++breaths;
    const double t = j["t_s"], vo2 = j["vo2_ml_min"], hr = j["hr_bpm"];
    EXPECT_GT(t, last_t);
    last_t = t;
    EXPECT_GT(vo2, 50.0);  // a 70-kg athlete at rest: ~320 ml/min, less on a swallowed breath
    EXPECT_LT(vo2, 4000.0);
    EXPECT_GT(hr, 40.0);
    EXPECT_LT(hr, 200.0);
    EXPECT_FALSE(j.contains("received_s"));
  }
  EXPECT_EQ(breaths, 12) << r.out;
  sim.signal(SIGTERM);
  EXPECT_EQ(sim.wait(std::chrono::seconds(3)), 0);
}

TEST(PhysioGasRead, RunsUntilInterruptedAndRefusesBadUsage) {
  test::TempDir dir;
  test::Process p({PHYSIO_BIN, "gas-read", "--device", (dir / "absent").string()});
  usleep(300000);  // it retries the absent device meanwhile
  p.signal(SIGINT);
  EXPECT_EQ(p.wait(std::chrono::seconds(2)), 0);
  const struct {
    std::vector<std::string> args;
    const char* says;
  } bad[] = {
      {{"gas-read"}, "--device PATH is required"},
      {{"gas-read", "--device", "/dev/null", "--baud", "12345"}, "bad value '12345' for --baud (want a standard baud rate"},
      {{"gas-read", "--device", "/dev/null", "--format", "x"}, "unknown protocol 'x'"},
      {{"gas-read", "--device", "/dev/null", "--columns", "t_s"}, "not field=NAME"},
      {{"gas-read", "--device"}, "--device needs a value"},
  };
  for (const auto& b : bad) {
    std::vector<std::string> argv{PHYSIO_BIN};
    argv.insert(argv.end(), b.args.begin(), b.args.end());
    const test::RunResult r = test::run(argv);
    EXPECT_EQ(r.exit_code, 2) << b.says;
    EXPECT_NE(r.err.find(b.says), std::string::npos) << r.err;
  }
}

TEST(PhysiodGas, SimulatedAnalyserStreamsThroughTheRealDriver) {
  test::TempDir dir;
  test::Process p({PHYSIOD_BIN, "--db", (dir / "s.db").string(), "--listen", "127.0.0.1:0", "--simulate"});
  const std::string url = test::daemon_url(p);
  ASSERT_FALSE(url.empty()) << p.output();
  const nlohmann::json g = test::wait_for_device(url, "gas", std::chrono::seconds(15), [](const nlohmann::json& d) {
    return d.is_object() && d["detail"].get<std::string>().find(" 0 breaths") == std::string::npos;
  });
  ASSERT_TRUE(g.is_object());
  EXPECT_EQ(g["source"], "simulated");
  EXPECT_EQ(g["state"], "streaming") << g.dump();
  EXPECT_EQ(g["detail"].get<std::string>().find(" 0 breaths"), std::string::npos) << g.dump();
  EXPECT_NE(g["detail"].get<std::string>().find("/dev/pts/"), std::string::npos) << g.dump();
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(std::chrono::seconds(2)), 0);
}

TEST(PhysiodGas, AMissingAnalyserIsReportedAndPickedUpWhenPluggedIn) {
  test::TempDir dir;
  const fs::path port = dir / "by-id" / "usb-COSMED_K5-if00";
  fs::create_directories(port.parent_path());
  test::write_file(dir / "physiod.json", nlohmann::json{{"gas", {{"port", port.string()}, {"baud", 115200}}}}.dump());
  test::Process p({PHYSIOD_BIN, "--config", (dir / "physiod.json").string(), "--db", (dir / "s.db").string(), "--listen",
                   "127.0.0.1:0"});
  const std::string url = test::daemon_url(p);
  ASSERT_FALSE(url.empty()) << p.output();
  nlohmann::json g = test::wait_for_device(url, "gas", std::chrono::seconds(5), [](const nlohmann::json& d) {
    return d.is_object() && d["state"] == "reconnecting";
  });
  EXPECT_EQ(g["state"], "reconnecting") << g.dump();
  EXPECT_NE(g["detail"].get<std::string>().find("No such file or directory"), std::string::npos) << g.dump();
  EXPECT_EQ(g["source"], "hardware");

  test::Pty pty;  // plugged in
  fs::create_symlink(pty.slave_path(), port);
  g = test::wait_for_device(url, "gas", std::chrono::seconds(8), [](const nlohmann::json& d) { return d.is_object() && d["state"] == "streaming"; });
  EXPECT_EQ(g["state"], "streaming") << g.dump();
  ASSERT_TRUE(pty.write("t;VO2;VCO2;HR\r\n1;1000,5;800;99\r\n"));
  g = test::wait_for_device(url, "gas", std::chrono::seconds(3), [](const nlohmann::json& d) {
    return d.is_object() && d["detail"].get<std::string>().find("; 1 breaths") != std::string::npos;
  });
  EXPECT_NE(g["detail"].get<std::string>().find("; 1 breaths"), std::string::npos) << g.dump();
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(std::chrono::seconds(2)), 0);
  EXPECT_NE(p.output().find("<4>physiod: gas analyser reconnecting"), std::string::npos) << p.output();
}

TEST(PhysiodGas, BadGasConfigurationExitsWithCode2AndNamesTheKey) {
  test::TempDir dir;
  const struct {
    nlohmann::json gas;
    std::string says;
  } cases[] = {
      {{{"baud", 12345}}, "key 'gas.baud': 12345 is not a standard baud rate"},
      {{{"columns", "oxygen"}}, "key 'gas.columns': column map entry 'oxygen'"},
      {{{"protocol", "cosmed-rt"}}, "key 'gas.protocol': unknown protocol 'cosmed-rt' (known: breath-csv)"},
  };
  for (const auto& c : cases) {
    test::write_file(dir / "bad.json", nlohmann::json{{"gas", c.gas}}.dump());
    const test::RunResult r = test::run({PHYSIOD_BIN, "--config", (dir / "bad.json").string(), "--db", (dir / "x.db").string()});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace
}  // namespace physiod
