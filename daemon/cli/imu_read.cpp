// physio imu-read: the field tool for the ankle IMU's wiring, in the spirit of i2cdump
// and gpsmon: opens the I2C bus, probes and configures the ICM-20948 through the real
// driver (drivers/imu/icm20948/icm20948.h) and prints one JSON object per sample
// ("class":"imu"), then a summary ("class":"summary"). The data-ready line is the INT
// pin on a GPIO (--drdy CHIP:LINE, libgpiod) or, without it, a timer at the read rate
// (the driver then reads the FIFO, whose count says how many samples arrived).
// --simulate runs the ICM-20948 device model on a simulated bus instead, driven in real
// time (drivers/imu/imu_stream.h: the loop physiod's IMU thread runs too).
// Exit: 0 on SIGINT/SIGTERM or when --count samples were printed; 1 when the bus, the
// line or the device cannot be used (one line on stderr); 2 on bad usage.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "api/json_text.h"
#include "daemon/cli/command.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/options.h"
#include "daemon/cli/stop_signal.h"
#include "daemon/imu_json.h"
#include "drivers/gpio/gpiod_line.h"
#include "drivers/imu/icm20948/icm20948.h"
#include "drivers/imu/imu_stream.h"
#include "drivers/imu/motion.h"

namespace physiod::cli {
namespace {

namespace imu = drivers::imu;
namespace gpio = drivers::gpio;
using json = nlohmann::ordered_json;  // "class" first, as gpsd writes its objects

constexpr std::string_view kUsage =
    "[--bus /dev/i2c-N] [--address 0x68|0x69] [--drdy CHIP:LINE] [--rate HZ] [--count N] [--simulate]\n"
    "  Reads the ICM-20948 (accelerometer, gyroscope, AK09916 magnetometer) and prints one JSON\n"
    "  object per sample: {\"class\":\"imu\",\"t_s\":..,\"seq\":..,\"accel_mps2\":[x,y,z],\"gyro_rps\":[..],\n"
    "  \"mag_uT\":[..],\"mag_fresh\":..,\"temp_c\":..} (t_s: seconds since the command started), then\n"
    "  {\"class\":\"summary\",\"samples\":..,\"rate_hz\":..,\"errors\":..,\"drops\":..,...}. State changes go\n"
    "  to stderr. Defaults: --bus /dev/i2c-1, --address 0x68, --rate 100 (the chip runs at\n"
    "  1125/(1+div) Hz: 102.3 Hz for 100; 4.4..1125). --drdy: the INT pin's GPIO line, e.g.\n"
    "  gpiochip0:17; without it a timer paces FIFO reads. --count N: stop after N samples.\n"
    "  --simulate: the device model on a simulated bus (a slow rotation, gravity, a 50 uT field),\n"
    "  driven in real time; --bus and --drdy are not used.";

constexpr std::int64_t kMaxWait_ns = 100'000'000;

int usage(Io& io, const std::string& message) { return usage_failure(io, "imu-read", message); }

constexpr OptionSpec kOptions[] = {{"--bus"},  {"--address"}, {"--drdy"},
                                   {"--rate"}, {"--count"},   {"--simulate", false}};

struct Options {
  std::string bus = "/dev/i2c-1";
  std::uint8_t address = imu::kIcm20948AddressAd0Low;
  std::string drdy;
  double rate_hz = 100.0;
  long count = -1;
  bool simulate = false;
};

// What the run saw, for the summary.
struct Tally {
  std::uint64_t samples = 0;
  std::int64_t first_t_ns = 0;
  std::int64_t last_t_ns = 0;
  std::optional<std::uint64_t> last_sequence;
  std::uint64_t drops = 0;  // samples the sequence says were lost
};

int run(const Args& args, Io& io) {
  Options o;
  try {
    for (const ParsedOption& opt : parse_options(args, kOptions).options) {
      if (opt.name == "--simulate") {
        o.simulate = true;
      } else if (opt.name == "--bus") {
        o.bus = opt.value;
      } else if (opt.name == "--address") {
        const std::string& v = opt.value;
        if (v == "0x68" || v == "0X68" || v == "104") {
          o.address = imu::kIcm20948AddressAd0Low;
        } else if (v == "0x69" || v == "0X69" || v == "105") {
          o.address = imu::kIcm20948AddressAd0High;
        } else {
          bad_value(opt, "0x68 or 0x69, the ICM-20948's addresses");
        }
      } else if (opt.name == "--drdy") {
        o.drdy = opt.value;
        const gpio::GpioLineSpecParsed p = gpio::parse_gpio_line_spec(o.drdy);
        if (!p.error.empty()) throw UsageError{"bad --drdy: " + p.error};
      } else if (opt.name == "--rate") {
        o.rate_hz = number_value(opt, "Hz");
      } else if (opt.name == "--count") {
        const auto n = to_int(opt.value);
        if (!n || *n < 1) bad_value(opt, "a number of samples >= 1");
        o.count = *n;
      }
    }
  } catch (const UsageError& e) {
    return usage(io, e.message);
  }
  imu::ImuStreamOptions so;
  so.bus = o.bus;
  so.drdy = o.drdy;
  so.driver.address = o.address;
  so.driver.rate_hz = o.rate_hz;
  so.consumer = "physio imu-read";
  // A slow rotation (0.5 rad/s about a skew axis) under gravity in a 50 uT field.
  if (o.simulate) so.simulate = imu::slow_tumble(0.5);
  if (const std::string why = imu::check_config(imu::stream_driver_config(so)); !why.empty()) return usage(io, why);

  const std::int64_t t0_ns = drivers::monotonic_now_ns();
  imu::ImuStreamOpened opened = imu::open_imu_stream(so);
  if (!opened.stream) {
    io.err << "physio imu-read: " << opened.message << "\n";
    return kExitFailure;
  }
  imu::ImuStream& stream = *opened.stream;
  const imu::Icm20948& driver = stream.driver();
  if (o.simulate)
    io.err << "physio imu-read: simulated ICM-20948 at " << (o.address == imu::kIcm20948AddressAd0Low ? "0x68" : "0x69")
           << " (slow rotation, gravity, 50 uT field), driven in real time\n";

  install_stop_handlers();
  Tally tally;
  std::vector<imu::ImuSample> samples;
  imu::Icm20948::State reported = imu::Icm20948::State::not_started;
  std::string reported_message;
  while (!stop_requested() && (o.count < 0 || static_cast<long>(tally.samples) < o.count)) {
    samples.clear();
    if (!stream.step(kMaxWait_ns, samples)) {
      io.err << "physio imu-read: " << stream.error() << "\n";
      return kExitFailure;
    }
    if (driver.state() != reported || driver.status_message() != reported_message) {
      reported = driver.state();
      reported_message = std::string(driver.status_message());
      if (reported == imu::Icm20948::State::failed) {
        io.err << "physio imu-read: " << reported_message << "\n";
        return kExitFailure;
      }
      if (reported == imu::Icm20948::State::streaming || reported == imu::Icm20948::State::backoff)
        io.err << "physio imu-read: " << reported_message << "\n";
    }
    for (const imu::ImuSample& s : samples) {
      if (o.count >= 0 && static_cast<long>(tally.samples) >= o.count) break;
      if (tally.last_sequence && s.sequence > *tally.last_sequence + 1)
        tally.drops += s.sequence - *tally.last_sequence - 1;
      tally.last_sequence = s.sequence;
      if (tally.samples == 0) tally.first_t_ns = s.t_ns;
      tally.last_t_ns = s.t_ns;
      ++tally.samples;
      io.out << api::json_text(daemon::imu_sample_json(static_cast<double>(s.t_ns - t0_ns) * 1e-9, s)) << '\n';
    }
    io.out.flush();
  }
  const imu::Icm20948Counters& c = driver.counters();
  const double span_s = static_cast<double>(tally.last_t_ns - tally.first_t_ns) / 1e9;
  const double rate_hz = tally.samples >= 2 && span_s > 0 ? static_cast<double>(tally.samples - 1) / span_s : 0.0;
  json summary{{"class", "summary"},
               {"source", o.simulate ? "simulated" : "hardware"},
               {"samples", tally.samples},
               {"rate_hz", daemon::rounded(rate_hz, 1e3)},
               {"odr_hz", daemon::rounded(driver.odr_hz(), 1e3)},
               {"mode", driver.fifo_mode() ? "fifo" : "direct"},
               {"data_ready", stream.data_ready_name()},
               {"errors", c.transfer_errors},
               {"drops", tally.drops},
               {"missed_edges", c.missed_edges},
               {"fifo_overflows", c.fifo_overflows},
               {"resets", c.resets},
               {"reconfigurations", c.reconfigurations},
               {"mag_samples", c.mag_samples},
               {"mag_overflows", c.mag_overflows},
               {"state", std::string(to_string(driver.state()))}};
  io.out << api::json_text(summary) << '\n';
  io.out.flush();
  return kExitOk;
}

const Registration kReg{{"imu-read", "read the ICM-20948 IMU on I2C and print its samples as JSON", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
