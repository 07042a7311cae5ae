// The session stages' cost on this machine (issue 14, "Cost"): a whole closed-loop stair
// session is recorded once from the simulators (the simulated athlete wearing the
// ICM-20948 model read by the real driver at the chip's rate, breathing through the
// virtual athlete of physiod --simulate, obeying the stages' cues), then its inputs are
// run again through fresh SessionStages (daemon/session/session_stages.h: phase detector,
// protocol controller, live cleaning, 1-s grid, two LiveFir, snapshots, and the
// whole-session fits at the stop) into a sink that only counts, R times per configuration:
//   live   the live identification's defaults (order 150, no forgetting, the input map
//          baseline_offset, warm-up 250; daemon/session/live_identification.h);
//   n400   the stress case, order 400 (warm-up 450; the factor is then 801 x 801).
// Reports the median CPU time of the stages' thread per second of session, its ratio to
// real time (the share of one core), the whole-session fits' share, and the peak RSS of
// this process (which also holds the recorded inputs: their size is printed).
//
//   build/release/bench/physiod_session_cost [--seconds S] [--rate HZ] [--repeat R] [--only live|stress]
//
// Defaults: S = 840 (12 min + 2 of recovery), HZ = 1125 (the chip's highest rate), R = 3.
// For instructions per session-second: perf stat -e instructions:u, or
// valgrind --tool=callgrind: both count the recording too, so take the difference of
// --only live --repeat 2 and --repeat 1 (one pass of the stages).
#include <sys/resource.h>
#include <sys/utsname.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/session/session_stages.h"
#include "daemon/simulated_athlete.h"
#include "model/kinetics/virtual_athlete.h"
#include "tests/support/simulated_imu.h"

namespace {

using namespace physiod;
using namespace physiod::daemon;
using namespace physiod::daemon::session;

constexpr std::int64_t kStep_ns = 10'000'000;  // the recording loop's step, as the IMU thread's 20 ms
constexpr double kAgeYears = 30.0;

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Counts what the stages publish; in the recording, hands the cues to the athlete.
class CountingSink final : public PipelineSink {
 public:
  explicit CountingSink(SimulatedAthlete* athlete = nullptr) : athlete_(athlete) {}
  void imu_sample(double, const drivers::imu::ImuSample&, const drivers::imu::ImuSample&) override { ++results; }
  void stride(const phase::StrideEvent&) override { ++results; }
  void phase_change(const phase::PhaseChange&) override { ++results; }
  void breath(double, const signal::BreathRecord&, const BreathCleaning&) override { ++results; }
  void device_status(double, const DeviceStatusInput&) override {}
  void protocol_event(const protocol::ProtocolEvent& e) override {
    ++results;
    if (athlete_ && e.kind == protocol::EventKind::cue) athlete_->cue_at(e.cue, e.t_s);
  }
  void zone(const ZoneReport&) override { ++results; }
  void model_snapshot(const LiveSnapshot&) override { ++snapshots; }
  void session_started(std::int64_t, std::int64_t, double) override {}
  void session_stopped(std::int64_t, double, const std::string&, const SessionResults& r) override {
    final_models = r.models.size();
  }
  void session_resumed(const ResumedSession&) override {}
  void marker(double, const std::string&) override {}

  long results = 0, snapshots = 0;
  std::size_t final_models = 0;

 private:
  SimulatedAthlete* athlete_;
};

SessionControl start_control() {
  SessionControl c{SessionControl::Kind::start, 1, 0, "", {}};
  c.protocol.age_years = kAgeYears;
  c.protocol.hr_max_bpm = protocol::hr_max_bpm_for_age(kAgeYears);
  c.software = "physiod bench";
  return c;
}

struct Recording {
  double rate_hz = 0.0;
  std::vector<MergedInput> inputs;  // start, samples and breaths in time order, stop
};

Recording record(double seconds, double rate_hz, std::ostream& log_out) {
  auto athlete = std::make_shared<SimulatedAthlete>();
  test::SimulatedImu chip([athlete](double t_s) { return athlete->motion_at(t_s); }, rate_hz);
  kinetics::AthleteOptions ao;
  ao.age_years = kAgeYears;
  ao.vo2max_ml_kg_min = 38.0;
  ao.hr_rest_bpm = 70.0;
  kinetics::VirtualAthlete breather(ao);
  Logger log(log_out, LogLevel::warning);
  CountingSink sink(athlete.get());
  Recording rec;
  std::optional<SessionStages> stages;
  std::size_t fed = 0;
  const auto add = [&](MergedInput m) {
    stages->process(m);
    rec.inputs.push_back(std::move(m));
  };
  for (std::int64_t now = 0; now <= static_cast<std::int64_t>(seconds * 1e9); now += kStep_ns) {
    const double t_s = static_cast<double>(now) * 1e-9;
    chip.step(now);
    if (!stages && chip.driver->odr_hz() > 0.0) {
      rec.rate_hz = chip.driver->odr_hz();
      stages.emplace(rec.rate_hz, 0, sink, log);
      add({now, start_control()});
    }
    if (!stages) continue;
    for (; fed < chip.samples.size(); ++fed) add({chip.samples[fed].t_ns, chip.samples[fed]});
    for (signal::BreathRecord& b : breather.advance_to(t_s, phase_of(athlete->activity_at(t_s)))) {
      b.received_ns = now;
      add({now, std::move(b)});
    }
  }
  add({static_cast<std::int64_t>(seconds * 1e9) + 1, SessionControl{SessionControl::Kind::stop, 1, 0, "x", {}}});
  return rec;
}

struct Cost {
  double cpu_s = 0.0, stop_cpu_s = 0.0;
  long snapshots = 0;
  std::size_t final_models = 0;
};

Cost run(const Recording& rec, const LiveIdentificationOptions& live, std::ostream& log_out) {
  Logger log(log_out, LogLevel::warning);
  CountingSink sink;
  SessionStages stages(rec.rate_hz, 0, sink, log, live);
  Cost c;
  const double t0 = thread_cpu_s();
  for (std::size_t i = 0; i + 1 < rec.inputs.size(); ++i) stages.process(rec.inputs[i]);
  const double t1 = thread_cpu_s();
  stages.process(rec.inputs.back());  // the stop: the whole-session fits
  c.stop_cpu_s = thread_cpu_s() - t1;
  c.cpu_s = thread_cpu_s() - t0;
  c.snapshots = sink.snapshots;
  c.final_models = sink.final_models;
  return c;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 840.0, rate_hz = 1125.0;
  int repeat = 3;
  std::string only;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--seconds") seconds = std::atof(argv[i + 1]);
    else if (a == "--rate") rate_hz = std::atof(argv[i + 1]);
    else if (a == "--repeat") repeat = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--only") only = argv[i + 1];
    else {
      std::fprintf(stderr, "usage: physiod_session_cost [--seconds S] [--rate HZ] [--repeat R] [--only live|stress]\n");
      return 2;
    }
  }
  utsname u{};
  uname(&u);
  std::ostringstream quiet;
  const Recording rec = record(seconds, rate_hz, quiet);
  std::printf("machine: %s %s %s; session %.0f s at the chip's %.2f Hz: %zu inputs (%.1f MB recorded)\n", u.sysname,
              u.release, u.machine, seconds, rec.rate_hz, rec.inputs.size(),
              static_cast<double>(rec.inputs.size() * sizeof(MergedInput)) / 1e6);
  LiveIdentificationOptions stress;
  stress.fir.order = 400;
  stress.fir.warmup_samples = 450;
  for (const auto& [name, live] : {std::pair{"live n150", LiveIdentificationOptions{}}, std::pair{"stress n400", stress}}) {
    if (!only.empty() && std::string(name).find(only) != 0) continue;
    std::vector<double> cpu, stop;
    Cost last;
    for (int r = 0; r < repeat; ++r) {
      last = run(rec, live, quiet);
      cpu.push_back(last.cpu_s);
      stop.push_back(last.stop_cpu_s);
    }
    const double per_s = median(cpu) / seconds;
    std::printf("%-12s median of %d: %.3f s CPU for the session = %.2f ms per session-second = %.2f %% of one core; "
                "of it the stop's whole-session fits %.3f s; %ld snapshots, %zu final models\n",
                name, repeat, median(cpu), 1e3 * per_s, 100.0 * per_s, median(stop), last.snapshots, last.final_models);
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("peak RSS of this process: %.1f MB (the recording included)\n", static_cast<double>(ru.ru_maxrss) / 1024.0);
  return 0;
}
