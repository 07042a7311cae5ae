// A register-level model of the ICM-20948 and of the AK09916 magnetometer inside it, for
// the driver tests and the daemon's --simulate mode: each is an i2c::I2cDevice on the
// simulated bus (drivers/i2c/simulated_bus.h). The ICM model samples a motion trajectory
// (drivers/imu/motion.h) at its output data rate, quantises and saturates it with the
// configured full scale, fills the data registers, the FIFO and the data-ready interrupt,
// and runs the auxiliary I2C master (slave 0..3 reads into EXT_SLV_SENS_DATA, slave 4
// single-byte transfers) against the AK09916 model it owns. Register facts:
// icm20948_registers.h (ICM-20948 datasheet DS-000189 rev 1.3) and ak09916_registers.h
// (AK09916 datasheet).
//
// What it models, as the chip does:
//  - four user banks (REG_BANK_SEL at 0x7F in each), auto-incrementing writes and reads,
//    FIFO_R_W reads that pop without incrementing, FIFO_COUNTH latching FIFO_COUNTL;
//  - reset values, DEVICE_RESET (self-clearing), SLEEP, CLKSEL = 7 (clock stopped),
//    PWR_MGMT_2 sensor disables (000 on, anything else off: the datasheet defines 000/111),
//    TEMP_DIS;
//  - the 1125 Hz internal clock, started when the chip wakes: the gyro samples on base
//    ticks k with k % (1 + GYRO_SMPLRT_DIV) == 0, the accelerometer on
//    k % (1 + ACCEL_SMPLRT_DIV) == 0 (latest value held between its samples). A "sample"
//    (data-ready, FIFO write, slave reads) is each gyro sample, or each accelerometer
//    sample when the gyro is off;
//  - INT_STATUS* clear-on-read (or on any read with INT_ANYRD_2CLEAR), the INT pin as a
//    callback fired on each rising edge: every event in pulse mode; in latch mode the
//    pin is held while an enabled status is set, so an edge only when it rises again (a
//    sample after the status was cleared, or latching/enabling with a status pending);
//    INT1_ACTL only inverts the level: still one callback per edge;
//  - the FIFO (default 512 bytes, the datasheet's figure; settable): records in register
//    order (accel xyz, gyro x/y/z, temp, then slave 0..3 EXT_SLV bytes), byte-wise
//    overflow (stream: oldest bytes overwritten, records misaligned as on the chip;
//    snapshot: new bytes dropped), FIFO_OVERFLOW_INT, FIFO_RST assert/de-assert;
//  - the I2C master: slaves run at each sample when I2C_MST_EN; slave 4 completes on the
//    next 1125 Hz base tick after I2C_SLV4_CTRL.EN (so a driver must wait and poll
//    I2C_SLV4_DONE), EN self-clears; a slave addressing nothing sets its NACK bit and
//    leaves zeros; bypass (BYPASS_EN with I2C_MST_EN off) makes the AK09916 answer on
//    the host bus at 0x0C (attach ak09916() there; it refuses while not in bypass);
//  - the AK09916's axes inside the package: x as the accel/gyro's, y and z reversed
//    (ak09916::kAxisSignInIcmFrame), so the mirrored field is (Bx, -By, -Bz) of the
//    motion's body-frame field.
// Not modelled: the DMP, low-power/duty-cycled modes (LP_EN, *_CYCLE), the DLPF itself
// (samples are the motion's instantaneous value), FCHOICE = 0 rates (9 / 4.5 kHz: the
// model keeps the divider's rate), self-test, offsets, FIFO watermark, FSYNC, sensor
// start-up delays after wake, writes into FIFO_R_W, FIFO_CFG, I2C_SLVn_REG_DIS / _GRP,
// the I2C master's own rate (I2C_MST_ODR_CONFIG) and delays (I2C_MST_DELAY_CTRL).
//
// Time is the caller's: advance_to(t_ns) runs the model up to t (register transfers
// happen "at" the last advance_to). Thread-compatible, not thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "drivers/i2c/i2c_device.h"
#include "drivers/imu/icm20948/ak09916_registers.h"
#include "drivers/imu/icm20948/icm20948_registers.h"
#include "drivers/imu/motion.h"

namespace physiod::drivers::imu {

// ---------------------------------------------------------------------------------------
// AK09916. Measurements at the mode's rate from the time the mode was written; ST1.DRDY
// when one is ready; DOR when one completed while the previous was never finished
// (ST2 not read); reading any of HXL..TMPS starts "data protection" (a measurement that
// completes meanwhile waits), reading ST2 ends the read: it clears DRDY and DOR and
// latches a waiting measurement (DRDY again);
// HOFL in ST2 when |Hx|+|Hy|+|Hz| > 4912 uT (data then saturated at +-32752, invalid);
// CNTL3.SRST resets it. The register address auto-increments 0x00..0x18 then wraps to
// 0x00, and 0x30..0x34 wraps to 0x30 (AK09916 datasheet, "read/write" sequence).
class Ak09916Model final : public i2c::I2cDevice {
 public:
  struct Counters {
    std::uint64_t measurements = 0;  // completed measurements
    std::uint64_t overruns = 0;      // measurements that set DOR
    std::uint64_t host_transfers = 0;  // on_write calls (bypass path)
    std::uint64_t aux_transfers = 0;   // transfers from the ICM's I2C master
  };

  // start_ns: the time that is t_s = 0 of the trajectory.
  explicit Ak09916Model(MotionTrajectory motion, std::int64_t start_ns = 0);

  // Host bus (bypass mode): a write [reg, data...] or [reg]; a read from the register
  // pointer on. No acknowledge unless the ICM put it on the host bus, or when absent.
  i2c::I2cStatus on_write(std::span<const std::uint8_t> bytes) override;
  i2c::I2cStatus on_read(std::span<std::uint8_t> bytes) override;

  // The ICM's auxiliary master: false when the magnetometer does not acknowledge.
  bool aux_write(std::uint8_t reg, std::span<const std::uint8_t> data);
  bool aux_read(std::uint8_t reg, std::span<std::uint8_t> out);

  // Runs the measurement clock up to t_ns (never backwards).
  void advance_to(std::int64_t t_ns);

  // The ICM's bypass switch (set by Icm20948Model).
  void set_host_reachable(bool reachable) { host_reachable_ = reachable; }
  bool host_reachable() const { return host_reachable_; }

  // Faults: not answering at all (an open AUX bus, a dead die); every measurement
  // overflowing (HOFL set, data saturated) whatever the field.
  void set_absent(bool absent) { absent_ = absent; }
  void set_overflow(bool overflow) { force_overflow_ = overflow; }

  // Power-on / SRST state: registers to defaults, power-down.
  void reset();

  ak09916::Mode mode() const { return mode_; }
  std::uint8_t peek(ak09916::Register reg) const { return regs_[ak09916::value(reg)]; }  // no side effects
  const Counters& counters() const { return counters_; }

 private:
  static constexpr int kRegisterCount = 0x35;

  void write_register(std::uint8_t reg, std::uint8_t v);
  std::uint8_t read_register(std::uint8_t reg);  // with the read side effects
  static std::uint8_t next_address(std::uint8_t reg);
  void measure(std::int64_t t_ns);
  void latch(const std::array<std::uint8_t, 6>& data, bool overflow);

  MotionTrajectory motion_;
  std::int64_t start_ns_;
  std::int64_t now_ns_;
  std::array<std::uint8_t, kRegisterCount> regs_{};
  std::uint8_t pointer_ = 0;
  ak09916::Mode mode_ = ak09916::Mode::POWER_DOWN;
  std::int64_t next_measurement_ns_ = 0;  // valid when mode_ measures
  std::int64_t period_ns_ = 0;            // continuous period, 0 in single / self-test
  bool protected_ = false;                // a data read started, ST2 not yet read
  bool waiting_ = false;                  // a measurement completed during protection
  std::array<std::uint8_t, 6> waiting_data_{};
  bool waiting_overflow_ = false;
  bool host_reachable_ = false;
  bool absent_ = false;
  bool force_overflow_ = false;
  Counters counters_;
};

// ---------------------------------------------------------------------------------------
// ICM-20948.
struct Icm20948ModelOptions {
  std::int64_t start_ns = 0;  // the model's time at construction = the trajectory's t_s = 0
  int fifo_size_bytes = icm20948::kFifoSizeDatasheetBytes;  // 512; 4096 is what boards show
  // The chip's clock error: > 0 runs fast, so samples come more often than 1125/(1+div)
  // Hz by the wall clock (a driver that timestamps from edges must not assume the
  // nominal rate).
  double clock_error_ppm = 0.0;
  // After a reset (DEVICE_RESET or spontaneous) the chip answers nothing for this long;
  // 0 (the default) answers at once. The datasheet's register start-up time is 11 ms typ.
  std::int64_t reset_unresponsive_ns = 0;
};

struct Icm20948ModelCounters {
  std::uint64_t samples = 0;        // samples generated (gyro ticks; accel ticks when the gyro is off)
  std::uint64_t accel_samples = 0;  // accelerometer ticks
  std::uint64_t interrupts = 0;     // rising edges on INT (callback calls, or would-be calls)
  std::uint64_t fifo_overflows = 0;  // sample writes that did not fit in the FIFO
  std::uint64_t fifo_bytes_written = 0;
  std::uint64_t resets = 0;          // DEVICE_RESET writes + spontaneous resets
  std::uint64_t spontaneous_resets = 0;
  std::uint64_t transfers = 0;       // host transfers begun (on_write calls)
  std::uint64_t refused_transfers = 0;  // answered with an injected no-ack / timeout / stuck
  std::uint64_t slave_nacks = 0;     // auxiliary-master transfers the slave did not acknowledge
};

class Icm20948Model final : public i2c::I2cDevice {
 public:
  using DataReadyCallback = std::function<void(std::int64_t t_ns)>;

  explicit Icm20948Model(MotionTrajectory motion, const Icm20948ModelOptions& options = {});
  Icm20948Model(const Icm20948Model&) = delete;
  Icm20948Model& operator=(const Icm20948Model&) = delete;

  // Host bus: a write [reg, data...] (auto-increment) or [reg] (sets the pointer); a read
  // from the pointer on (auto-increment; FIFO_R_W pops and stays).
  i2c::I2cStatus on_write(std::span<const std::uint8_t> bytes) override;
  i2c::I2cStatus on_read(std::span<std::uint8_t> bytes) override;

  // Runs the chip (and the AK09916) up to t_ns; an earlier t is ignored.
  void advance_to(std::int64_t t_ns);
  std::int64_t now_ns() const { return now_ns_; }

  // Called with the time of each rising edge of INT (see the file comment).
  void set_data_ready_callback(DataReadyCallback callback) { data_ready_ = std::move(callback); }

  // The magnetometer: attach it to the host bus at ak09916::kI2cAddress for bypass mode.
  Ak09916Model& ak09916() { return ak_; }
  const Ak09916Model& ak09916() const { return ak_; }

  // ---- Faults ----
  void fail_next_no_ack(int count) { no_ack_next_ = count > 0 ? count : 0; }
  void fail_next_timeout(int count) { timeout_next_ = count > 0 ? count : 0; }
  // Stuck (holding SCL low): every transfer times out until released.
  void set_stuck(bool stuck) { stuck_ = stuck; }
  // WHO_AM_I reads this from now on (and after resets); std::nullopt restores 0xEA.
  void set_who_am_i(std::optional<std::uint8_t> who_am_i);
  // A brown-out at t_ns: every register to its default (asleep), FIFO emptied, the
  // AK09916 reset too (same supply). Replaces a pending one.
  void schedule_spontaneous_reset(std::int64_t t_ns) { spontaneous_reset_ns_ = t_ns; }
  void set_magnetometer_absent(bool absent) { ak_.set_absent(absent); }
  void set_magnetometer_overflow(bool overflow) { ak_.set_overflow(overflow); }

  // ---- Inspection (no side effects) ----
  std::uint8_t peek(icm20948::Bank0 reg) const { return regs_[0][icm20948::value(reg)]; }
  std::uint8_t peek(icm20948::Bank2 reg) const { return regs_[2][icm20948::value(reg)]; }
  std::uint8_t peek(icm20948::Bank3 reg) const { return regs_[3][icm20948::value(reg)]; }
  icm20948::Bank bank() const { return static_cast<icm20948::Bank>(bank_ << icm20948::kBankSelShift); }
  bool clock_running() const { return clock_running_; }
  int fifo_count() const { return fifo_size_; }
  const Icm20948ModelCounters& counters() const { return counters_; }
  double gyro_odr_hz() const;   // from the current divider
  double accel_odr_hz() const;

 private:
  static constexpr int kRegsPerBank = 128;

  i2c::I2cStatus refuse_if_faulty();
  void write_register(std::uint8_t reg, std::uint8_t v);
  std::uint8_t read_register(std::uint8_t reg);
  void load_defaults();
  void device_reset();
  void update_clock();
  void update_bypass();
  void run_until(std::int64_t t_ns);
  void tick(std::int64_t k, std::int64_t t_ns);
  void sample(std::int64_t t_ns, const MotionState& m, bool accel, bool gyro, bool event);
  void run_slaves(std::int64_t t_ns);
  void run_slave4(std::int64_t t_ns);
  void fifo_write_sample();
  void fifo_push(std::span<const std::uint8_t> bytes);
  std::uint8_t fifo_pop();
  void raise_interrupt(std::int64_t t_ns);
  void update_int_pin();
  std::int64_t tick_time(std::int64_t k) const;
  void put_be16(std::uint8_t reg, std::int16_t v);

  MotionTrajectory motion_;
  Icm20948ModelOptions options_;
  Ak09916Model ak_;
  DataReadyCallback data_ready_;

  std::array<std::array<std::uint8_t, kRegsPerBank>, icm20948::kBankCount> regs_{};
  int bank_ = 0;
  std::uint8_t pointer_ = 0;
  std::int64_t now_ns_;

  // Clock: base tick k happens at clock_start_ns_ + k * base_period_ns_.
  bool clock_running_ = false;
  std::int64_t clock_start_ns_ = 0;
  std::int64_t next_tick_ = 1;
  double base_period_ns_;

  // FIFO: a ring of fifo_capacity_ bytes.
  std::vector<std::uint8_t> fifo_;
  int fifo_head_ = 0;  // oldest byte
  int fifo_size_ = 0;
  std::uint8_t fifo_last_read_ = 0;  // an empty FIFO repeats it
  std::uint8_t fifo_count_l_latched_ = 0;
  bool fifo_held_in_reset_ = false;

  // Per-slave EXT_SLV_SENS_DATA placement of the last run (for FIFO_EN_1).
  std::array<int, 4> slave_offset_{};
  std::array<int, 4> slave_length_{};

  bool slave4_pending_ = false;
  bool int_pin_high_ = false;

  // Faults.
  int no_ack_next_ = 0;
  int timeout_next_ = 0;
  bool stuck_ = false;
  i2c::I2cError current_refusal_ = i2c::I2cError::none;
  std::optional<std::uint8_t> who_am_i_override_;
  std::optional<std::int64_t> spontaneous_reset_ns_;
  std::int64_t unresponsive_until_ns_ = 0;

  Icm20948ModelCounters counters_;
};

}  // namespace physiod::drivers::imu
