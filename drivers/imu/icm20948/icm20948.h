// The ICM-20948 driver: accelerometer, gyroscope and the AK09916 magnetometer behind the
// chip's auxiliary I2C master, on an I2C bus it is given (never owns), with the INT pin's
// data-ready edges (or a timer's ticks) handed in by the caller. Register facts come
// from icm20948_registers.h and ak09916_registers.h (ICM-20948 datasheet DS-000189
// rev 1.3: the register map and the user bank 0-3 register descriptions; AK09916
// datasheet section 9, registers).
//
// A small state machine, driven by the caller's clock (every call takes now_ns; the
// driver never sleeps and never reads a clock, so tests run in simulated time):
//
//   not_started --poll--> probe (REG_BANK_SEL, WHO_AM_I) --0xEA--> DEVICE_RESET
//        --> waiting_reset (100 ms, then PWR_MGMT_1 reads its reset value 0x41)
//        --> configuring (the configuration program: wake, sensors, rate, DLPF, INT pin,
//            the I2C master, the AK09916 through slave 4, slave 0, the FIFO; then every
//            table entry read back and compared) --> streaming
//   streaming --register drifted / no samples--> configuring  (counted: reconfigurations)
//   any state --max_consecutive_errors transfer failures / WHO_AM_I changed-->
//        backoff (100 ms doubling to 5 s) --> probe ... (counted: resets)
//   the first probe refused (no device, not an ICM-20948) --> failed (fail_on_first_probe)
//
// The probe reads before it writes: 0x68 is also the DS3231/DS1307 real-time clocks'
// address, and a DEVICE_RESET written to one of those would set its year register (0x06).
//
// Sample path (on_data_ready), chosen by the output data rate:
//  - direct (ODR up to fifo_above_hz): one burst per data-ready edge of ACCEL_XOUT_H..
//    EXT_SLV_SENS_DATA_08 (bank 0 0x2D..0x43, 23 bytes: accel, gyro, temperature and the
//    AK09916's ST1..ST2 as slave 0 read them at that sample), timestamped with the edge.
//  - FIFO (above it, and always with a timer instead of the INT pin: a timer's ticks
//    are not the chip's samples, and only FIFO_COUNT says how many arrived): the same
//    23-byte record per sample in the FIFO (accel, gyro, temp, slave 0: register order),
//    read every ~ODR/fifo_read_hz samples as FIFO_COUNT then the whole frames in one
//    burst; each frame is one data-ready edge, the newest frame read takes the newest
//    edge's time and the older ones are back-computed at the ODR. A FIFO that cannot
//    take another frame (snapshot mode: the chip drops what does not fit) is an
//    overflow: counted, the FIFO reset, and the samples lost show as a sequence gap.
//
// INT pin: active high, push-pull, a 50 us pulse per sample (INT_PIN_CFG = 0), not
// latched: a latched pin stays high until the host reads, so in FIFO mode (one read per
// ~10 samples) the samples between reads would make no edge, and the edge count is what
// maps FIFO frames to times. The Pi's GPIO edge detector latches a 50 us pulse.
//
// The caller calls poll(now) on every loop iteration (it is cheap when nothing is due:
// it advances reset/wait/configure and, while streaming, re-reads a few configuration
// entries every check_interval_ns) and on_data_ready() with the edges a line read gave.
// Errors are values: a failed transfer is counted and shows in status_message(); nothing
// throws on these paths. Thread-compatible, not thread-safe: one owner thread.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/device_state.h"
#include "drivers/gpio/data_ready_line.h"
#include "drivers/i2c/i2c_bus.h"
#include "drivers/imu/icm20948/ak09916_registers.h"
#include "drivers/imu/icm20948/icm20948_config.h"
#include "drivers/imu/icm20948/icm20948_registers.h"
#include "drivers/imu/icm20948/icm20948_samples.h"
#include "drivers/imu/imu_sample.h"

namespace physiod::drivers::imu {

struct Icm20948Counters {
  std::uint64_t transfers = 0;         // bus calls made (register selects included)
  std::uint64_t transfer_errors = 0;   // bus calls that failed
  std::uint64_t resets = 0;            // recoveries through DEVICE_RESET (error bursts, WHO_AM_I changes)
  std::uint64_t reconfigurations = 0;  // a drifted register or a stalled stream: configured again
  std::uint64_t fifo_overflows = 0;    // FIFO reads that found it full (then reset)
  std::uint64_t missed_edges = 0;      // edge gaps beyond 1.5 periods plus the line's EdgeRead::missed
  std::uint64_t skipped_samples = 0;   // direct mode: samples overwritten before they were read
  std::uint64_t mag_overflows = 0;     // AK09916 measurements with ST2.HOFL
  std::uint64_t mag_overruns = 0;      // AK09916 ST1.DOR seen (a measurement skipped)
  std::uint64_t mag_samples = 0;       // fresh magnetometer measurements delivered
  std::uint64_t samples = 0;           // samples delivered
};

class Icm20948 {
 public:
  enum class State {
    not_started,    // before the first poll()
    waiting_reset,  // DEVICE_RESET written, waiting for the chip
    configuring,    // running the configuration program
    streaming,      // delivering samples
    backoff,        // lost; the next probe is due at next_poll_ns()
    failed,         // gave up: status_message() says why
  };

  // `bus` must outlive the driver. A configuration that check_config() refuses leaves the
  // driver failed at the first poll(), with that message.
  Icm20948(i2c::I2cBus& bus, Icm20948Config config);

  // Advances the state machine; while streaming re-checks the configuration and watches
  // for a stalled stream. Call it on every loop iteration, at the latest at next_poll_ns().
  void poll(std::int64_t now_ns);

  // The edges one read of the data-ready line gave (oldest first) and the ones the line
  // says it lost; appends the samples read to `out` and returns how many. Nothing is
  // read unless streaming; in FIFO mode it reads when enough frames are due.
  std::size_t on_data_ready(std::span<const gpio::Edge> edges, std::uint64_t line_missed, std::int64_t now_ns,
                            std::vector<ImuSample>& out);
  std::vector<ImuSample> on_data_ready(const gpio::EdgeRead& read, std::int64_t now_ns);

  State state() const { return state_; }
  DeviceState device_state() const;
  std::string_view status_message() const { return message_; }
  const Icm20948Counters& counters() const { return counters_; }
  const Icm20948Config& config() const { return config_; }

  // The latest time poll() wants to be called (INT64_MAX when failed).
  std::int64_t next_poll_ns() const;
  double odr_hz() const { return rates_.odr_hz; }     // the chip's output data rate, Hz
  const ImuScale& scale() const { return scale_; }  // what every sample's counts are converted with
  bool fifo_mode() const { return rates_.fifo_mode; }
  bool magnetometer_active() const { return mag_active_; }
  // What a timer line should tick at when the INT pin is not wired (FIFO reads per second).
  double read_rate_hz() const;
  // The configuration table (the registers written, read back and re-checked).
  std::span<const Icm20948Setting> settings() const { return settings_; }

 private:
  using Step = Icm20948Step;
  enum class StepResult { done, wait, failed };

  // Bus access, counted; bank selects cached.
  bool select_bank(icm20948::Bank bank);
  bool read_regs(icm20948::Bank bank, std::uint8_t reg, std::span<std::uint8_t> into);
  bool write_reg(icm20948::Bank bank, std::uint8_t reg, std::uint8_t value);
  bool transfer_failed(const i2c::I2cStatus& status, std::string_view what);

  void build_program();
  void start(std::int64_t now_ns);  // probe + reset
  void wait_reset(std::int64_t now_ns);
  void configure(std::int64_t now_ns);
  StepResult run_step(const Step& step, std::int64_t now_ns);
  void start_streaming(std::int64_t now_ns);
  void check_configuration(std::int64_t now_ns);
  void reconfigure(std::int64_t now_ns, std::string why);
  void lose(std::int64_t now_ns, std::string why);
  void fail(std::string why);

  std::size_t read_direct(std::span<const gpio::Edge> edges, std::uint64_t line_missed, std::vector<ImuSample>& out);
  std::size_t read_fifo(std::span<const gpio::Edge> edges, std::uint64_t line_missed, std::int64_t now_ns,
                        std::vector<ImuSample>& out);
  std::uint64_t count_gaps(std::span<const gpio::Edge> edges, std::uint64_t line_missed);
  bool reset_fifo();
  void restart_fifo(std::int64_t now_ns);  // reset_fifo(), and the stream's bookkeeping with it
  std::int64_t slave4_timeout_ns() const;
  ImuSample decode(std::span<const std::uint8_t> frame, std::int64_t t_ns);
  std::uint64_t next_sequence(std::int64_t t_ns);
  std::string where() const;  // "0x68 on /dev/i2c-1"

  i2c::I2cBus& bus_;
  Icm20948Config config_;
  std::string config_error_;

  // Derived from the configuration.
  Icm20948Rates rates_;
  bool mag_active_ = false;
  std::size_t frame_bytes_ = 0;
  std::uint64_t frames_per_read_ = 1;
  ImuScale scale_;  // every sample's, from the full scales
  std::vector<Icm20948Setting> settings_;
  std::vector<Step> program_;

  State state_ = State::not_started;
  std::string message_;
  Icm20948Counters counters_;
  std::optional<icm20948::Bank> bank_;  // what REG_BANK_SEL holds, when known
  int consecutive_errors_ = 0;
  std::string last_error_;
  bool streamed_once_ = false;

  // Timing of the waits (the caller's clock).
  std::int64_t due_ns_ = 0;           // next step of reset/configure/backoff
  std::int64_t reset_at_ns_ = 0;
  std::int64_t backoff_ns_ = 0;
  std::size_t step_ = 0;              // program cursor
  bool step_started_ = false;         // a slave-4 transfer issued, awaiting I2C_SLV4_DONE
  std::int64_t step_deadline_ns_ = 0;
  int configure_attempts_ = 0;
  bool mag_failed_ = false;           // the AK09916 did not answer: stream without it

  // Streaming.
  std::int64_t stream_start_ns_ = 0;
  std::int64_t next_check_ns_ = 0;
  std::size_t check_cursor_ = 0;
  std::int64_t last_data_ns_ = 0;     // when samples last arrived (for the stall watch)
  bool samples_since_configure_ = false;
  std::optional<std::int64_t> last_edge_ns_;
  std::uint64_t pending_frames_ = 0;  // FIFO frames announced by edges, not read yet
  std::int64_t pending_newest_ns_ = 0;
  std::int64_t last_read_ns_ = 0;
  std::uint64_t reported_missed_credit_ = 0;
  std::optional<std::int64_t> last_sample_ns_;
  std::uint64_t next_sequence_ = 0;
  std::uint64_t last_sequence_ = 0;
  bool sequence_resync_ = false;      // first sample after a (re)start: sequence from the time gap
  std::vector<std::uint8_t> buffer_;  // FIFO burst, reused
};

std::string_view to_string(Icm20948::State s);

}  // namespace physiod::drivers::imu
