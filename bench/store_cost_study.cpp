// The session store's cost on this machine: one simulated session-minute (1125 Hz raw IMU
// in one chunk per second, ~20 breaths/min, two events per second, two model snapshots
// every 5 s) written through the StoreWriter with one commit per session-second, once
// with synchronous=FULL (the daemon's setting) and once with NORMAL for comparison.
// Reports the median and 90th-percentile COMMIT latency (the fsync of the WAL), the bytes
// written to disk per session-minute including WAL and checkpoints (/proc/self/io
// write_bytes: what this process sent to the block layer; ext4's own journal is not in it),
// and the CPU time per session-second (encoding the chunks, SQLite, the writer thread).
//
//   build/release/bench/physiod_store_study [--dir DIR] [--minutes N] [--paced]
//
// DIR (default: the current folder) must be on the disk to measure, not a tmpfs.
// --paced feeds one session-second per wall-clock second, as a session does (the disk's
// writeback then runs between commits); without it the minute is written flat out.
#include <sys/statfs.h>
#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "db/imu_chunk.h"
#include "db/session_store.h"
#include "db/store_writer.h"
#include "model/text/utc_time.h"

namespace {

using namespace physiod::db;

constexpr int kImuRateHz = 1125;
constexpr int kBreathEverySeconds = 3;            // ~20 breaths/min
constexpr int kEventsPerSecond = 2;               // a phase and a stride event
constexpr int kSnapshotEverySeconds = 5;          // the live model frame period, per output
constexpr std::size_t kSnapshotJsonBytes = 4096;  // impulse response (n = 150) + sd, as text
constexpr double kMsPerSecond = 1000.0;
constexpr long kTmpfsMagic = 0x01021994;  // TMPFS_MAGIC, linux/magic.h

struct IoCounters {
  long long wchar = 0;        // bytes passed to write()
  long long write_bytes = 0;  // bytes sent to the block layer
};

IoCounters read_io() {
  std::ifstream in("/proc/self/io");
  IoCounters c;
  std::string key;
  long long value = 0;
  while (in >> key >> value) {
    if (key == "wchar:") c.wchar = value;
    if (key == "write_bytes:") c.write_bytes = value;
  }
  return c;
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

StoredImuChunk imu_chunk(std::int64_t session, std::int64_t seq, int second) {
  ImuChunk c;
  c.scale = {2, 3, 9.80665 / 4096.0, 0.00106422515, 0.15, 1.0 / 333.87, 21.0};
  c.samples.resize(kImuRateHz);
  for (int i = 0; i < kImuRateHz; ++i) {
    auto& s = c.samples[static_cast<std::size_t>(i)];
    s.t_ns = static_cast<std::int64_t>(second) * 1'000'000'000 + static_cast<std::int64_t>(i) * 888'889;
    s.sequence = static_cast<std::uint64_t>(second * kImuRateHz + i);
    // Noisy counts, as a real IMU gives (they do not compress: SQLite stores them as is).
    for (int a = 0; a < 3; ++a) {
      s.accel_counts[a] = static_cast<std::int16_t>((i * 7919 + a * 104729 + second) % 8192 - 4096);
      s.gyro_counts[a] = static_cast<std::int16_t>((i * 6007 + a * 7741 + second) % 2000 - 1000);
      s.mag_counts[a] = static_cast<std::int16_t>((i * 31 + a) % 400 - 200);
    }
    s.temp_counts = static_cast<std::int16_t>(1200 + i % 3);
    s.mag_fresh = i % 11 == 0;
  }
  return {session,
          seq,
          static_cast<double>(second),
          kImuChunkFormatVersion,
          static_cast<std::uint32_t>(kImuRateHz),
          encode_imu_chunk(c)};
}

struct Result {
  double median_commit_ms = 0, p90_commit_ms = 0;
  double write_bytes_per_min = 0, wchar_per_min = 0;
  double cpu_ms_per_session_s = 0;
  double payload_bytes_per_min = 0;  // blobs and texts handed to the writer
  std::uint64_t wal_bytes = 0, commits = 0, checkpoints = 0;
  std::uintmax_t db_bytes = 0;
};

Result run(const std::filesystem::path& dir, Synchronous sync, int minutes, bool paced) {
  const auto path = dir / (sync == Synchronous::full ? "store_full.db" : "store_normal.db");
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + suffix);
  std::int64_t session = 0;
  {
    Database d = Database::open(path);
    session = create_session(
        d, NewSession{std::nullopt, physiod::text::utc_text(std::chrono::system_clock::now()), "{}", "{}", "bench", ""});
  }
  StoreWriterOptions options;
  options.commit_interval = std::chrono::hours{24};  // one flush() per session-second
  options.open.synchronous = sync;
  const std::string snapshot_json(kSnapshotJsonBytes, '1');

  const IoCounters io0 = read_io();
  const double cpu0 = cpu_seconds();
  std::vector<double> commit_ms;
  Result r;
  {
    StoreWriter w(path, options);
    std::int64_t seq = 0;
    std::size_t payload = 0;
    const int seconds = 60 * minutes;
    const auto start = std::chrono::steady_clock::now();
    for (int s = 0; s < seconds; ++s) {
      if (paced) std::this_thread::sleep_until(start + std::chrono::seconds{s});
      StoredImuChunk chunk = imu_chunk(session, ++seq, s);
      payload += chunk.blob.size();
      w.push_imu(std::move(chunk));
      if (s % kBreathEverySeconds == 0) {
        StoredBreath b;
        b.session_id = session;
        b.seq = ++seq;
        b.t_s = s + 0.3;
        b.analyser_t_s = s + 0.1;
        b.vo2_ml_min = 1500.0 + s;
        b.vco2_ml_min = 1300.0 + s;
        b.hr_bpm = 140.0;
        b.rf_bpm = 24.0;
        b.vt_l = 1.6;
        b.ve_l_min = 38.0;
        b.rer = 0.87;
        w.push(b);
      }
      for (int e = 0; e < kEventsPerSecond; ++e)
        w.push(StoredEvent{session, ++seq, s + 0.4 * e, e == 0 ? "phase" : "stride", R"({"phase":"ascending"})"});
      if (s % kSnapshotEverySeconds == 0) {
        payload += 2 * snapshot_json.size();
        w.push(StoredSnapshot{session, ++seq, static_cast<double>(s), ModelOutput::vo2, snapshot_json});
        w.push(StoredSnapshot{session, ++seq, static_cast<double>(s), ModelOutput::vco2, snapshot_json});
      }
      if (!w.flush()) throw std::runtime_error("commit failed: " + w.status().last_error);
      commit_ms.push_back(w.status().last_commit_s * 1e3);
    }
    r.payload_bytes_per_min = static_cast<double>(payload) / minutes;
    w.stop();  // includes the TRUNCATE checkpoint of the session's end
    const auto st = w.status();
    r.wal_bytes = st.wal_bytes_written;
    r.commits = st.commits;
    r.checkpoints = st.checkpoints;
  }
  const double cpu1 = cpu_seconds();
  const IoCounters io1 = read_io();
  std::sort(commit_ms.begin(), commit_ms.end());
  r.median_commit_ms = commit_ms[commit_ms.size() / 2];
  r.p90_commit_ms = commit_ms[commit_ms.size() * 9 / 10];
  r.write_bytes_per_min = static_cast<double>(io1.write_bytes - io0.write_bytes) / minutes;
  r.wchar_per_min = static_cast<double>(io1.wchar - io0.wchar) / minutes;
  r.cpu_ms_per_session_s = (cpu1 - cpu0) * 1e3 / (60.0 * minutes);
  r.db_bytes = std::filesystem::file_size(path);
  return r;
}

void print(const char* name, const Result& r, int minutes) {
  std::printf(
      "%-7s commit median %7.3f ms  p90 %7.3f ms | disk %6.2f MB/min (write() %6.2f MB/min, WAL %6.2f MB/min,"
      " payload %5.2f MB/min) | CPU %6.3f ms per session-s (%.2f %% of a core) | db %.2f MB, %llu commits,"
      " %llu checkpoints\n",
      name, r.median_commit_ms, r.p90_commit_ms, r.write_bytes_per_min / 1e6, r.wchar_per_min / 1e6,
      static_cast<double>(r.wal_bytes) / 1e6 / minutes, r.payload_bytes_per_min / 1e6, r.cpu_ms_per_session_s,
      100.0 * r.cpu_ms_per_session_s / kMsPerSecond, static_cast<double>(r.db_bytes) / 1e6,
      static_cast<unsigned long long>(r.commits), static_cast<unsigned long long>(r.checkpoints));
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dir = std::filesystem::current_path();
  int minutes = 1;
  bool paced = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--dir" && i + 1 < argc) {
      dir = argv[++i];
    } else if (a == "--paced") {
      paced = true;
    } else if (a == "--minutes" && i + 1 < argc) {
      minutes = std::max(1, std::stoi(argv[++i]));
    } else {
      std::cerr << "usage: physiod_store_study [--dir DIR] [--minutes N] [--paced]\n";
      return 2;
    }
  }
  try {
    std::filesystem::create_directories(dir);
    utsname u{};
    uname(&u);
    struct statfs fs {};
    statfs(dir.c_str(), &fs);
    std::printf("command: ");
    for (int i = 0; i < argc; ++i) std::printf("%s ", argv[i]);
    std::printf("\nmachine: %s %s %s, %s, %u cores; SQLite %s\n", u.sysname, u.release, u.machine, cpu_model().c_str(),
                std::thread::hardware_concurrency(), sqlite3_libversion());
    std::printf("folder: %s (filesystem magic 0x%lx%s)\n", dir.c_str(), static_cast<long>(fs.f_type),
                fs.f_type == kTmpfsMagic ? ", a tmpfs: fsync is free here, choose another --dir" : "");
    std::printf(
        "session: %d min, IMU %d Hz in 1 chunk/s (%zu bytes), a breath every %d s, %d events/s, "
        "2 snapshots of %zu bytes every %d s; one commit per session-second%s\n",
        minutes, kImuRateHz, kImuChunkHeaderBytes + kImuRateHz * kImuChunkSampleBytes, kBreathEverySeconds,
        kEventsPerSecond, kSnapshotJsonBytes, kSnapshotEverySeconds, paced ? ", paced at real time" : ", flat out");
    const Result full = run(dir, Synchronous::full, minutes, paced);
    const Result normal = run(dir, Synchronous::normal, minutes, paced);
    print("FULL", full, minutes);
    print("NORMAL", normal, minutes);
    std::printf("FULL / NORMAL: commit median x%.2f, disk bytes x%.2f, CPU x%.2f\n",
                full.median_commit_ms / normal.median_commit_ms,
                normal.write_bytes_per_min > 0 ? full.write_bytes_per_min / normal.write_bytes_per_min : 0.0,
                full.cpu_ms_per_session_s / normal.cpu_ms_per_session_s);
  } catch (const std::exception& e) {
    std::cerr << "physiod_store_study: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
