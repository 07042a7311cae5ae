// The ICM-20948 driver (drivers/imu/icm20948/icm20948.h) against the register-level
// device model (icm20948_model.h) on the simulated bus, in simulated time. Expected
// register values are written out from the datasheet (ICM-20948 DS-000189 rev 1.3, the
// user bank register maps and descriptions; AK09916 datasheet section 9), not taken
// from the driver; conversions are checked against the datasheet
// sensitivities (accel 16384/8192/4096/2048 LSB/g, gyro 131/65.5/32.8/16.4 LSB/dps,
// temperature 333.87 LSB/degC offset 21 degC, magnetometer 0.15 uT/LSB) within one LSB of
// the motion fed to the model. Also: a refused probe (wrong WHO_AM_I, no device), the
// recovery after a burst of no-acknowledge errors and after a spontaneous reset, a
// drifted register, a FIFO overflow, lost data-ready edges, a 60 s run at 1125 Hz with
// nothing lost, a direct-mode run at 102 Hz through a VirtualLine, and a short
// real-time run on a TimerLine (loose bounds: timing is not what this asserts).
#include <gtest/gtest.h>
#include <poll.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "drivers/gpio/timer_line.h"
#include "drivers/gpio/virtual_line.h"
#include "drivers/i2c/linux_i2c_bus.h"
#include "drivers/i2c/simulated_bus.h"
#include "drivers/i2c/syscalls.h"
#include "drivers/imu/icm20948/icm20948.h"
#include "drivers/imu/icm20948/icm20948_model.h"
#include "drivers/imu/motion.h"

namespace physiod::drivers::imu {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;
constexpr double kG = 9.80665;
constexpr double kDegToRad = std::numbers::pi / 180.0;

// Datasheet sensitivities (DS-000189 tables 1 and 2), indexed by FS_SEL.
constexpr double kAccelLsbPerG[4] = {16384.0, 8192.0, 4096.0, 2048.0};
constexpr double kAccelRangeG[4] = {2.0, 4.0, 8.0, 16.0};
constexpr double kGyroLsbPerDps[4] = {131.0, 65.5, 32.8, 16.4};
constexpr double kGyroRangeDps[4] = {250.0, 500.0, 1000.0, 2000.0};

// A register write the chip received: the bank it was in, the register, the byte.
struct Write {
  int bank;
  std::uint8_t reg;
  std::uint8_t value;
  bool operator==(const Write&) const = default;
};

std::string to_text(const Write& w) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "bank %d 0x%02X <- 0x%02X", w.bank, w.reg, w.value);
  return buf;
}

// Sits between the bus and the model and records every register write (not the
// register-pointer writes that start a read, nor REG_BANK_SEL: the bank is recorded
// with each write, as the model held it).
class RecordingDevice final : public i2c::I2cDevice {
 public:
  explicit RecordingDevice(Icm20948Model& model) : model_(model) {}
  i2c::I2cStatus on_write(std::span<const std::uint8_t> bytes) override {
    const int bank = icm20948::bank_index(model_.bank());
    const i2c::I2cStatus st = model_.on_write(bytes);
    if (st && bytes.size() >= 2 && bytes[0] != icm20948::value(icm20948::Bank0::REG_BANK_SEL))
      for (std::size_t i = 1; i < bytes.size(); ++i)
        writes.push_back({bank, static_cast<std::uint8_t>(bytes[0] + i - 1), bytes[i]});
    return st;
  }
  i2c::I2cStatus on_read(std::span<std::uint8_t> bytes) override { return model_.on_read(bytes); }
  std::vector<Write> writes;

 private:
  Icm20948Model& model_;
};

// The model on a simulated bus with the driver, stepped together in simulated time.
// Edges from the model's INT callback are collected and handed to the driver after each
// step (or through a VirtualLine when one is given).
//
// The bus is the simulated one, or the real i2c-dev backend (LinuxI2cBus) whose ioctls
// DeviceSyscalls (drivers/i2c/syscalls.h) decodes and hands to the same model: then the
// backend's struct i2c_msg building is what carries every transfer.
enum class Backend { simulated, i2c_dev };

std::unique_ptr<i2c::LinuxI2cBus> open_through(i2c::DeviceSyscalls& adapter) {
  i2c::LinuxI2cBusOpened opened = i2c::open_linux_i2c_bus("/dev/i2c-1", {}, adapter.table());
  EXPECT_TRUE(opened.bus) << opened.message;
  return std::move(opened.bus);
}

class Rig {
 public:
  Rig(MotionTrajectory motion, Icm20948Config config, Icm20948ModelOptions model_options = {},
      Backend backend = Backend::simulated)
      : model(std::move(motion), model_options),
        recorder(model),
        adapter(recorder, config.address),
        linux_bus(backend == Backend::i2c_dev ? open_through(adapter) : nullptr),
        driver(linux_bus ? static_cast<i2c::I2cBus&>(*linux_bus) : bus, config),
        now(model_options.start_ns) {
    EXPECT_TRUE(bus.attach(config.address, recorder));
    model.set_data_ready_callback([this](std::int64_t t_ns) {
      if (line) {
        line->raise(t_ns);
      } else {
        edges.push_back({t_ns});
      }
    });
  }

  // One step of `dt`: the chip runs, then the driver polls and reads what is pending.
  void step(std::int64_t dt, bool deliver = true) {
    now += dt;
    model.advance_to(now);
    driver.poll(now);
    if (!deliver) return;
    if (line) {
      const gpio::EdgeRead r = line->read_edges();
      driver.on_data_ready(r.edges, r.missed, now, samples);
    } else if (!edges.empty()) {
      driver.on_data_ready(edges, 0, now, samples);
      edges.clear();
    }
    if (driver.state() == Icm20948::State::streaming && !streaming_seen) {
      streaming_seen = true;
      model_samples_at_stream = model.counters().samples;
      mag_measurements_at_stream = model.ak09916().counters().measurements;
    }
  }
  void run_for(std::int64_t duration, std::int64_t dt = kMs) {
    for (const std::int64_t end = now + duration; now < end;) step(dt);
  }
  bool run_until_streaming(std::int64_t timeout = 2 * kS) {
    for (const std::int64_t end = now + timeout; now < end;) {
      step(kMs);
      if (driver.state() == Icm20948::State::streaming) return true;
    }
    return false;
  }
  // Hands over what the line still holds and lets a read period pass without the chip
  // running, so every sample made so far is delivered.
  void flush() {
    const std::int64_t later = now + 50 * kMs;
    if (line) {
      const gpio::EdgeRead r = line->read_edges();
      driver.on_data_ready(r.edges, r.missed, later, samples);
    } else {
      driver.on_data_ready(edges, 0, later, samples);
      edges.clear();
    }
  }
  std::uint64_t model_samples_since_stream() const { return model.counters().samples - model_samples_at_stream; }

  Icm20948Model model;
  RecordingDevice recorder;
  i2c::SimulatedBus bus;                    // the driver's bus with Backend::simulated
  i2c::DeviceSyscalls adapter;              // what the i2c-dev backend's ioctls reach
  std::unique_ptr<i2c::LinuxI2cBus> linux_bus;  // the driver's bus with Backend::i2c_dev
  Icm20948 driver;
  std::unique_ptr<gpio::VirtualLine> line;
  std::vector<gpio::Edge> edges;
  std::vector<ImuSample> samples;
  std::int64_t now;
  bool streaming_seen = false;
  std::uint64_t model_samples_at_stream = 0;
  std::uint64_t mag_measurements_at_stream = 0;
};

Icm20948Config config_at(double rate_hz) {
  Icm20948Config c;
  c.rate_hz = rate_hz;
  return c;
}

// A still trajectory with chosen readings.
MotionTrajectory constant_motion(const Eigen::Vector3d& f_mps2, const Eigen::Vector3d& w_rps,
                                 const Eigen::Vector3d& field_uT, double temp_c) {
  return [=](double) {
    MotionState s;
    s.specific_force_mps2 = f_mps2;
    s.angular_rate_rps = w_rps;
    s.field_uT = field_uT;
    s.temp_c = temp_c;
    return s;
  };
}

// Sequence numbers step by one, timestamps by one period (to 2 ns: the model's and the
// driver's times are whole nanoseconds).
void expect_contiguous(const std::vector<ImuSample>& s, double odr_hz) {
  const double period_ns = 1e9 / odr_hz;
  std::size_t bad_seq = 0, bad_t = 0;
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i].sequence != s[i - 1].sequence + 1) ++bad_seq;
    if (std::abs(static_cast<double>(s[i].t_ns - s[i - 1].t_ns) - period_ns) > 2.0 && ++bad_t <= 3)
      ADD_FAILURE() << "sample " << i << ": dt " << s[i].t_ns - s[i - 1].t_ns << " ns, sequence " << s[i].sequence;
  }
  EXPECT_EQ(bad_seq, 0u);
  EXPECT_EQ(bad_t, 0u);
}

// ---- Configuration as data ---------------------------------------------------------------

TEST(Icm20948Driver, ConfigChecksAndDerivedRates) {
  EXPECT_EQ(check_config(config_at(100)), "");
  EXPECT_NE(check_config(config_at(2000)), "");
  EXPECT_NE(check_config(config_at(1)), "");
  Icm20948Config direct_on_timer = config_at(100);
  direct_on_timer.read_mode = Icm20948ReadMode::direct;
  direct_on_timer.edges_are_samples = false;
  EXPECT_NE(check_config(direct_on_timer), "");

  i2c::SimulatedBus bus;
  // 1125 / (1 + 10) = 102.27 Hz is the nearest to 100 Hz; 1125 / (1 + 0) = 1125 Hz.
  EXPECT_NEAR(Icm20948(bus, config_at(100)).odr_hz(), 1125.0 / 11.0, 1e-9);
  EXPECT_NEAR(Icm20948(bus, config_at(1125)).odr_hz(), 1125.0, 1e-9);
  EXPECT_NEAR(Icm20948(bus, config_at(500)).odr_hz(), 562.5, 1e-9);
  EXPECT_FALSE(Icm20948(bus, config_at(100)).fifo_mode());
  EXPECT_TRUE(Icm20948(bus, config_at(1125)).fifo_mode());
  Icm20948Config timer = config_at(100);
  timer.edges_are_samples = false;
  EXPECT_TRUE(Icm20948(bus, timer).fifo_mode());  // a timer's ticks need the FIFO count

  // DLPF: the widest datasheet bandwidth at most ODR / 4.
  EXPECT_EQ(gyro_dlpfcfg_for(1125.0), 0);     // 196.6 Hz <= 281 Hz (361.4 Hz is not)
  EXPECT_EQ(gyro_dlpfcfg_for(1125.0 / 11), 4);  // 23.9 Hz <= 25.6 Hz
  EXPECT_EQ(accel_dlpfcfg_for(1125.0 / 11), 4);
  EXPECT_EQ(gyro_dlpfcfg_for(562.5), 2);  // 119.5 Hz <= 140.6 Hz

  Icm20948 bad(bus, config_at(5000));
  bad.poll(0);
  EXPECT_EQ(bad.state(), Icm20948::State::failed);
  EXPECT_NE(bad.status_message().find("rate"), std::string_view::npos) << bad.status_message();
}

// ---- Init sequence -------------------------------------------------------------------

// The writes of the configuration program at 100 Hz with the default configuration, from
// the datasheet (bank, register, value).
std::vector<Write> datasheet_init_at_100hz() {
  // 100 Hz requested: GYRO_SMPLRT_DIV = 10 (102.27 Hz), DLPFCFG 4 (23.9 Hz), +-2000 dps
  // (FS_SEL 3), +-16 g (FS_SEL 3), FCHOICE 1: (4 << 3) | (3 << 1) | 1 = 0x27.
  return {
      {0, 0x06, 0x80},  // PWR_MGMT_1: DEVICE_RESET
      {0, 0x06, 0x01},  // PWR_MGMT_1: awake, CLKSEL = 1 (auto)
      {0, 0x07, 0x00},  // PWR_MGMT_2: accel and gyro on
      {0, 0x05, 0x00},  // LP_CONFIG: I2C master not duty-cycled
      {0, 0x03, 0x00},  // USER_CTRL: FIFO and I2C master off while configuring
      {2, 0x00, 0x0A},  // GYRO_SMPLRT_DIV = 10
      {2, 0x01, 0x27},  // GYRO_CONFIG_1
      {2, 0x10, 0x00},  // ACCEL_SMPLRT_DIV_1
      {2, 0x11, 0x0A},  // ACCEL_SMPLRT_DIV_2 = 10
      {2, 0x14, 0x27},  // ACCEL_CONFIG
      {2, 0x09, 0x01},  // ODR_ALIGN_EN
      {0, 0x0F, 0x00},  // INT_PIN_CFG: active high, push-pull, 50 us pulse
      {0, 0x11, 0x01},  // INT_ENABLE_1: RAW_DATA_0_RDY_EN
      {3, 0x01, 0x17},  // I2C_MST_CTRL: I2C_MST_P_NSR | clock 7 (345.6 kHz)
      {3, 0x02, 0x80},  // I2C_MST_DELAY_CTRL: DELAY_ES_SHADOW
      {3, 0x05, 0x00},  // I2C_SLV0_CTRL off
      {0, 0x03, 0x22},  // USER_CTRL: I2C_MST_EN | I2C_MST_RST
      // Slave 4 to the AK09916 (0x0C): write CNTL3 (0x32) = SRST.
      {3, 0x13, 0x0C}, {3, 0x14, 0x32}, {3, 0x16, 0x01}, {3, 0x15, 0x80},
      // Read WIA1 (0x00), WIA2 (0x01): address | 0x80 (read).
      {3, 0x13, 0x8C}, {3, 0x14, 0x00}, {3, 0x15, 0x80},
      {3, 0x13, 0x8C}, {3, 0x14, 0x01}, {3, 0x15, 0x80},
      // Write CNTL2 (0x31) = 0x08 (continuous mode 4, 100 Hz), read it back.
      {3, 0x13, 0x0C}, {3, 0x14, 0x31}, {3, 0x16, 0x08}, {3, 0x15, 0x80},
      {3, 0x13, 0x8C}, {3, 0x14, 0x31}, {3, 0x15, 0x80},
      // Slave 0: read 9 bytes from ST1 (0x10) at every sample.
      {3, 0x03, 0x8C}, {3, 0x04, 0x10}, {3, 0x05, 0x89},
      {0, 0x66, 0x00},  // FIFO_EN_1 (direct mode: no FIFO)
      {0, 0x67, 0x00},  // FIFO_EN_2
      {0, 0x69, 0x1F},  // FIFO_MODE: snapshot
      {0, 0x76, 0x00},  // FIFO_CFG
      {0, 0x03, 0x20},  // USER_CTRL: I2C_MST_EN
  };
}

std::string listing(const std::vector<Write>& writes) {
  std::string text;
  for (const Write& w : writes) text += to_text(w) + "\n";
  return text;
}

TEST(Icm20948Driver, InitSequenceWritesTheDatasheetValuesInOrder) {
  Rig rig(still_motion(), config_at(100));
  ASSERT_TRUE(rig.run_until_streaming()) << rig.driver.status_message();
  EXPECT_EQ(to_string(rig.driver.state()), "streaming");

  EXPECT_EQ(listing(rig.recorder.writes), listing(datasheet_init_at_100hz()));

  // The final register state.
  const Icm20948Model& m = rig.model;
  EXPECT_EQ(m.peek(icm20948::Bank0::PWR_MGMT_1), 0x01);
  EXPECT_EQ(m.peek(icm20948::Bank0::USER_CTRL), 0x20);
  EXPECT_EQ(m.peek(icm20948::Bank0::INT_PIN_CFG), 0x00);
  EXPECT_EQ(m.peek(icm20948::Bank0::INT_ENABLE_1), 0x01);
  EXPECT_EQ(m.peek(icm20948::Bank2::GYRO_SMPLRT_DIV), 10);
  EXPECT_EQ(m.peek(icm20948::Bank2::GYRO_CONFIG_1), 0x27);
  EXPECT_EQ(m.peek(icm20948::Bank2::ACCEL_CONFIG), 0x27);
  EXPECT_EQ(m.peek(icm20948::Bank3::I2C_SLV0_CTRL), 0x89);
  EXPECT_EQ(m.bank(), icm20948::Bank::USER_BANK_0);
  EXPECT_EQ(m.ak09916().mode(), ak09916::Mode::CONTINUOUS_100HZ);
  EXPECT_NEAR(m.gyro_odr_hz(), 102.2727, 1e-3);
  EXPECT_NEAR(m.accel_odr_hz(), 102.2727, 1e-3);
  EXPECT_EQ(rig.driver.counters().transfer_errors, 0u);
  std::printf("init: %zu register writes, %llu transfers, streaming after %.1f ms\n", rig.recorder.writes.size(),
              static_cast<unsigned long long>(rig.driver.counters().transfers), rig.now / 1e6);
}

TEST(Icm20948Driver, FifoModeConfiguresTheFifoRecord) {
  Rig rig(still_motion(), config_at(1125));
  ASSERT_TRUE(rig.run_until_streaming()) << rig.driver.status_message();
  const Icm20948Model& m = rig.model;
  EXPECT_EQ(m.peek(icm20948::Bank2::GYRO_SMPLRT_DIV), 0);
  EXPECT_EQ(m.peek(icm20948::Bank2::GYRO_CONFIG_1), 0x07);  // DLPFCFG 0 (196.6 Hz), 2000 dps, FCHOICE
  EXPECT_EQ(m.peek(icm20948::Bank0::FIFO_EN_1), 0x01);      // SLV_0_FIFO_EN
  EXPECT_EQ(m.peek(icm20948::Bank0::FIFO_EN_2), 0x1F);      // accel, gyro x/y/z, temperature
  EXPECT_EQ(m.peek(icm20948::Bank0::FIFO_CFG), 0x01);
  EXPECT_EQ(m.peek(icm20948::Bank0::USER_CTRL), 0x60);      // FIFO_EN | I2C_MST_EN
  // The FIFO was reset as streaming began: the last FIFO_RST writes are 0x1F then 0x00.
  const auto& w = rig.recorder.writes;
  ASSERT_GE(w.size(), 2u);
  EXPECT_EQ(w[w.size() - 2], (Write{0, 0x68, 0x1F}));
  EXPECT_EQ(w[w.size() - 1], (Write{0, 0x68, 0x00}));
}

// ---- Conversions -----------------------------------------------------------------------

TEST(Icm20948Driver, ConvertsEveryFullScaleWithinOneLsb) {
  const Eigen::Vector3d field_uT(22.53, -7.41, -41.27);  // not multiples of 0.15 uT
  const double temp_c = 31.7;
  for (int fs = 0; fs < 4; ++fs) {
    // Inside each range, at fractions of full scale that are not whole LSBs.
    const Eigen::Vector3d f_mps2 = Eigen::Vector3d(0.3137, -0.7071, 0.9123) * kAccelRangeG[fs] * kG;
    const Eigen::Vector3d w_rps = Eigen::Vector3d(-0.8765, 0.3333, 0.6789) * kGyroRangeDps[fs] * kDegToRad;
    Icm20948Config c = config_at(100);
    c.accel_fs = static_cast<icm20948::AccelFs>(fs);
    c.gyro_fs = static_cast<icm20948::GyroFs>(fs);
    Rig rig(constant_motion(f_mps2, w_rps, field_uT, temp_c), c);
    ASSERT_TRUE(rig.run_until_streaming()) << rig.driver.status_message();
    rig.run_for(200 * kMs);
    ASSERT_GE(rig.samples.size(), 15u);
    const double accel_lsb = kG / kAccelLsbPerG[fs];
    const double gyro_lsb = kDegToRad / kGyroLsbPerDps[fs];
    double worst_a = 0, worst_g = 0, worst_m = 0, worst_t = 0;
    for (const ImuSample& s : rig.samples) {
      worst_a = std::max(worst_a, (s.accel_mps2 - f_mps2).cwiseAbs().maxCoeff());
      worst_g = std::max(worst_g, (s.gyro_rps - w_rps).cwiseAbs().maxCoeff());
      worst_m = std::max(worst_m, (s.mag_uT - field_uT).cwiseAbs().maxCoeff());
      worst_t = std::max(worst_t, std::abs(s.temp_c - temp_c));
    }
    EXPECT_LE(worst_a, accel_lsb) << "accel FS_SEL " << fs;
    EXPECT_LE(worst_g, gyro_lsb) << "gyro FS_SEL " << fs;
    EXPECT_LE(worst_m, 0.15) << "mag (0.15 uT/LSB; y and z turned onto the ICM axes)";
    EXPECT_LE(worst_t, 1.0 / 333.87);
    std::printf("FS_SEL %d: accel worst %.5f m/s^2 (LSB %.5f), gyro worst %.6f rad/s (LSB %.6f), mag worst %.3f uT, "
                "temp worst %.4f degC\n",
                fs, worst_a, accel_lsb, worst_g, gyro_lsb, worst_m, worst_t);
  }
}

// The SI members are to_si() of the counts and scale the sample carries, bit for bit (a
// replay from stored counts recomputes them exactly), and the scale is the datasheet's
// for the configured full scales, in both read modes.
TEST(Icm20948Driver, SiValuesAreToSiOfTheCountsExactly) {
  const Eigen::Vector3d field_uT(22.53, -7.41, -41.27);
  for (const double rate : {100.0, 1125.0}) {
    for (int fs = 0; fs < 4; ++fs) {
      const Eigen::Vector3d f_mps2 = Eigen::Vector3d(0.3137, -0.7071, 0.9123) * kAccelRangeG[fs] * kG;
      const Eigen::Vector3d w_rps = Eigen::Vector3d(-0.8765, 0.3333, 0.6789) * kGyroRangeDps[fs] * kDegToRad;
      Icm20948Config c = config_at(rate);
      c.accel_fs = static_cast<icm20948::AccelFs>(fs);
      c.gyro_fs = static_cast<icm20948::GyroFs>(3 - fs);  // the two ranges independent
      const Eigen::Vector3d w_in_range = w_rps * kGyroRangeDps[3 - fs] / kGyroRangeDps[fs];
      Rig rig(constant_motion(f_mps2, w_in_range, field_uT, 31.7), c);
      ASSERT_TRUE(rig.run_until_streaming()) << rig.driver.status_message();
      rig.run_for(100 * kMs);
      rig.flush();
      ASSERT_GE(rig.samples.size(), 8u);
      const ImuSample& s = rig.samples.back();
      EXPECT_EQ(s.scale.accel_fs_code, fs);
      EXPECT_EQ(s.scale.gyro_fs_code, 3 - fs);
      EXPECT_EQ(s.scale.accel_mps2_per_count, kG / kAccelLsbPerG[fs]);
      EXPECT_EQ(s.scale.gyro_rps_per_count, kDegToRad / kGyroLsbPerDps[3 - fs]);
      EXPECT_EQ(s.scale.mag_uT_per_count, 0.15);
      EXPECT_EQ(s.scale.temp_c_per_count, 1.0 / 333.87);
      EXPECT_EQ(s.scale.temp_offset_c, 21.0);
      EXPECT_EQ(rig.driver.scale(), s.scale);
      // The counts are the model's quantisation of the motion (within half an LSB), with
      // the magnetometer's y and z turned onto the ICM's axes.
      EXPECT_NEAR(s.counts.accel[0], f_mps2.x() / (kG / kAccelLsbPerG[fs]), 0.5);
      EXPECT_NEAR(s.counts.mag[1], field_uT.y() / 0.15, 0.5);
      EXPECT_NEAR(s.counts.mag[2], field_uT.z() / 0.15, 0.5);
      for (const ImuSample& x : rig.samples) {
        const ImuSi si = to_si(x.counts, x.scale);
        EXPECT_EQ(x.scale, s.scale);
        for (int i = 0; i < 3; ++i) {
          EXPECT_EQ(x.accel_mps2[i], si.accel_mps2[i]) << rate << " Hz, FS " << fs << ", axis " << i;
          EXPECT_EQ(x.gyro_rps[i], si.gyro_rps[i]) << rate << " Hz, FS " << fs << ", axis " << i;
          EXPECT_EQ(x.mag_uT[i], si.mag_uT[i]) << rate << " Hz, FS " << fs << ", axis " << i;
        }
        EXPECT_EQ(x.temp_c, si.temp_c);
      }
    }
  }
}

TEST(Icm20948Driver, SaturatesAtFullScale) {
  // 20 g and 3000 dps on x: beyond the 16 g / 2000 dps ranges.
  const Eigen::Vector3d f_mps2(20 * kG, 0, kG);
  const Eigen::Vector3d w_rps(3000 * kDegToRad, 0, 0);
  Rig rig(constant_motion(f_mps2, w_rps, mid_latitude_field_uT(), 25), config_at(100));
  ASSERT_TRUE(rig.run_until_streaming());
  rig.run_for(50 * kMs);
  ASSERT_FALSE(rig.samples.empty());
  EXPECT_NEAR(rig.samples.back().accel_mps2.x(), 32767 * kG / 2048, 1e-9);
  EXPECT_NEAR(rig.samples.back().gyro_rps.x(), 32767 * kDegToRad / 16.4, 1e-9);
}

TEST(Icm20948Driver, TimestampsMatchTheMotionInBothModes) {
  // A tumble at 3 rad/s: gravity's direction in the body turns 3 mrad per ms, so a
  // sample stamped 1 ms off is ~29 mm/s^2 away from motion(t): six LSB at 16 g. The
  // FIFO's back-computed times must be as good as the direct mode's edge times.
  const MotionTrajectory motion = slow_tumble(3.0);
  for (const double rate : {100.0, 1125.0}) {
    Rig rig(motion, config_at(rate));
    ASSERT_TRUE(rig.run_until_streaming());
    rig.run_for(500 * kMs);
    ASSERT_GE(rig.samples.size(), 40u);
    double worst = 0;
    for (const ImuSample& s : rig.samples) {
      const MotionState truth = motion(static_cast<double>(s.t_ns) / 1e9);
      worst = std::max(worst, (s.accel_mps2 - truth.specific_force_mps2).cwiseAbs().maxCoeff());
    }
    EXPECT_LE(worst, kG / 2048) << rate << " Hz";
    std::printf("%.0f Hz (%s): %zu samples, accel vs motion(t) worst %.5f m/s^2\n", rate,
                rig.driver.fifo_mode() ? "FIFO" : "direct", rig.samples.size(), worst);
  }
}

TEST(Icm20948Driver, MagnetometerFreshnessAndOverflow) {
  Rig rig(still_motion(), config_at(100));
  ASSERT_TRUE(rig.run_until_streaming());
  rig.run_for(2 * kS);
  rig.flush();
  const auto& c = rig.driver.counters();
  // 100 Hz measurements read at 102.27 Hz: each one once, none overrun.
  const std::uint64_t made = rig.model.ak09916().counters().measurements - rig.mag_measurements_at_stream;
  EXPECT_NEAR(static_cast<double>(c.mag_samples), static_cast<double>(made), 1.0);
  EXPECT_EQ(c.mag_overruns, 0u);
  EXPECT_EQ(c.mag_overflows, 0u);
  std::printf("mag: %llu fresh of %llu samples, %llu measurements made\n",
              static_cast<unsigned long long>(c.mag_samples), static_cast<unsigned long long>(c.samples),
              static_cast<unsigned long long>(made));

  rig.model.set_magnetometer_overflow(true);
  rig.run_for(200 * kMs);
  EXPECT_GE(rig.driver.counters().mag_overflows, 15u);
  EXPECT_TRUE(rig.samples.back().mag_overflow);
}

TEST(Icm20948Driver, AbsentMagnetometerStreamsAccelAndGyro) {
  Rig rig(still_motion(), config_at(100));
  rig.model.set_magnetometer_absent(true);
  ASSERT_TRUE(rig.run_until_streaming(3 * kS)) << rig.driver.status_message();
  EXPECT_FALSE(rig.driver.magnetometer_active());
  EXPECT_NE(rig.driver.status_message().find("magnetometer"), std::string_view::npos) << rig.driver.status_message();
  rig.run_for(100 * kMs);
  ASSERT_FALSE(rig.samples.empty());
  EXPECT_NEAR(rig.samples.back().accel_mps2.z(), kG, kG / 2048);
  EXPECT_FALSE(rig.samples.back().mag_fresh);
}

// ---- Refused probes --------------------------------------------------------------------

TEST(Icm20948Driver, WrongWhoAmIIsRefusedWithoutWriting) {
  Rig rig(still_motion(), config_at(100));
  rig.model.set_who_am_i(0x12);
  rig.run_for(300 * kMs);
  EXPECT_EQ(rig.driver.state(), Icm20948::State::failed);
  EXPECT_EQ(rig.driver.device_state(), DeviceState::failed);
  EXPECT_EQ(rig.driver.status_message(), "WHO_AM_I 0x12 at 0x68 on simulated: not an ICM-20948 (want 0xEA)");
  EXPECT_TRUE(rig.recorder.writes.empty()) << "the probe wrote " << to_text(rig.recorder.writes.front());
}

TEST(Icm20948Driver, AbsentDeviceIsRefused) {
  i2c::SimulatedBus bus;
  Icm20948Config c = config_at(100);
  c.address = 0x69;
  Icm20948 driver(bus, c);
  driver.poll(0);
  EXPECT_EQ(driver.state(), Icm20948::State::failed);
  EXPECT_EQ(driver.status_message(), "no device at 0x69 on simulated");
  EXPECT_EQ(driver.next_poll_ns(), std::numeric_limits<std::int64_t>::max());
}

TEST(Icm20948Driver, AbsentDeviceIsRetriedWhenAskedTo) {
  Icm20948Config c = config_at(100);
  c.fail_on_first_probe = false;
  Rig rig(still_motion(), c);
  rig.bus.detach(0x68);
  rig.run_for(500 * kMs);
  EXPECT_EQ(rig.driver.state(), Icm20948::State::backoff);
  EXPECT_EQ(rig.driver.device_state(), DeviceState::reconnecting);
  ASSERT_TRUE(rig.bus.attach(0x68, rig.recorder));  // plugged in
  EXPECT_TRUE(rig.run_until_streaming(6 * kS)) << rig.driver.status_message();
}

// ---- Recovery --------------------------------------------------------------------------

TEST(Icm20948Driver, RecoversFromABurstOfNoAcknowledge) {
  Rig rig(still_motion(), config_at(100));
  ASSERT_TRUE(rig.run_until_streaming());
  rig.run_for(500 * kMs);
  const std::size_t before = rig.samples.size();
  const std::int64_t t_fault = rig.now;
  rig.bus.fail_next(8, i2c::I2cError::no_ack);
  rig.run_for(100 * kMs);
  EXPECT_NE(rig.driver.state(), Icm20948::State::streaming);
  EXPECT_EQ(rig.driver.counters().resets, 1u);
  EXPECT_NE(rig.driver.status_message().find("no_ack"), std::string_view::npos) << rig.driver.status_message();
  ASSERT_TRUE(rig.run_until_streaming(5 * kS)) << rig.driver.status_message();
  const double recovery_s = (rig.now - t_fault) / 1e9;
  rig.run_for(500 * kMs);
  const auto& c = rig.driver.counters();
  EXPECT_EQ(c.transfer_errors, 8u);
  EXPECT_EQ(c.resets, 1u);  // one reset; the failed re-probes only back off
  ASSERT_GT(rig.samples.size(), before + 40);
  EXPECT_NEAR(rig.samples.back().accel_mps2.z(), kG, kG / 2048);
  // The sequence shows the samples lost while it recovered.
  const ImuSample& first_after = rig.samples[before];
  const ImuSample& last_before = rig.samples[before - 1];
  const double gap_periods = (first_after.t_ns - last_before.t_ns) * rig.driver.odr_hz() / 1e9;
  EXPECT_NEAR(static_cast<double>(first_after.sequence - last_before.sequence), gap_periods, 1.0);
  std::printf("no-ack burst: streaming again after %.3f s, %llu transfers, sequence jumped by %llu\n", recovery_s,
              static_cast<unsigned long long>(c.transfers),
              static_cast<unsigned long long>(first_after.sequence - last_before.sequence));
}

TEST(Icm20948Driver, RecoversFromASpontaneousReset) {
  for (const double rate : {100.0, 1125.0}) {
    Rig rig(still_motion(), config_at(rate));
    ASSERT_TRUE(rig.run_until_streaming());
    rig.run_for(300 * kMs);
    const std::size_t before = rig.samples.size();
    rig.model.schedule_spontaneous_reset(rig.now + 5 * kMs);
    const std::int64_t t_fault = rig.now + 5 * kMs;
    rig.run_for(50 * kMs);
    ASSERT_TRUE(rig.run_until_streaming(2 * kS)) << rig.driver.status_message();
    const double recovery_s = (rig.now - t_fault) / 1e9;
    rig.run_for(300 * kMs);
    const auto& c = rig.driver.counters();
    EXPECT_EQ(rig.model.counters().spontaneous_resets, 1u);
    EXPECT_GE(c.reconfigurations, 1u);
    EXPECT_EQ(c.resets, 0u);
    EXPECT_LT(recovery_s, 0.5);
    ASSERT_GT(rig.samples.size(), before + 20);
    EXPECT_NEAR(rig.samples.back().accel_mps2.z(), kG, kG / 2048);
    EXPECT_NEAR(rig.samples.back().mag_uT.z(), mid_latitude_field_uT().z(), 0.15);
    std::printf("%.0f Hz: spontaneous reset: %llu reconfiguration(s), streaming again after %.3f s\n", rate,
                static_cast<unsigned long long>(c.reconfigurations), recovery_s);
  }
}

TEST(Icm20948Driver, DriftedRegisterIsReconfigured) {
  Rig rig(still_motion(), config_at(100));
  ASSERT_TRUE(rig.run_until_streaming());
  rig.run_for(100 * kMs);
  // Something else on the bus changes GYRO_CONFIG_1 (bank 2) and puts bank 0 back.
  const std::uint8_t to_bank2[] = {0x7F, 0x20}, fs_250[] = {0x01, 0x01}, to_bank0[] = {0x7F, 0x00};
  ASSERT_TRUE(rig.bus.write(0x68, to_bank2));
  ASSERT_TRUE(rig.bus.write(0x68, fs_250));
  ASSERT_TRUE(rig.bus.write(0x68, to_bank0));
  rig.run_for(300 * kMs);
  EXPECT_EQ(rig.driver.counters().reconfigurations, 1u);
  EXPECT_EQ(rig.driver.state(), Icm20948::State::streaming);
  EXPECT_EQ(rig.model.peek(icm20948::Bank2::GYRO_CONFIG_1), 0x27);
}

TEST(Icm20948Driver, WhoAmIChangeWhileStreamingResets) {
  Rig rig(still_motion(), config_at(100));
  ASSERT_TRUE(rig.run_until_streaming());
  rig.model.set_who_am_i(0x00);
  rig.run_for(1 * kS);  // the re-check cycle (28 entries, 2 per 50 ms) comes round in 0.7 s
  EXPECT_GE(rig.driver.counters().resets, 1u);
  EXPECT_EQ(rig.driver.device_state(), DeviceState::reconnecting);
  rig.model.set_who_am_i(std::nullopt);
  EXPECT_TRUE(rig.run_until_streaming(6 * kS)) << rig.driver.status_message();
}

// ---- The FIFO: nothing lost, overflow, lost edges --------------------------------------

TEST(Icm20948Driver, SixtySecondsAt1125HzLoseNothing) {
  Rig rig(slow_tumble(0.5), config_at(1125));
  rig.line = std::move(gpio::make_virtual_line().line);
  ASSERT_TRUE(rig.line);
  ASSERT_TRUE(rig.run_until_streaming());
  rig.run_for(60 * kS);
  rig.flush();
  const auto& c = rig.driver.counters();
  const std::uint64_t made = rig.model_samples_since_stream();
  EXPECT_EQ(c.samples, made);
  EXPECT_EQ(rig.samples.size(), made);
  EXPECT_EQ(c.fifo_overflows, 0u);
  EXPECT_EQ(c.missed_edges, 0u);
  EXPECT_EQ(c.transfer_errors, 0u);
  EXPECT_EQ(rig.samples.front().sequence, 0u);
  expect_contiguous(rig.samples, 1125.0);
  const double frames_per_read = static_cast<double>(c.samples) / static_cast<double>(rig.bus.counters().transfers);
  std::printf("60 s at 1125 Hz: %llu samples (model made %llu), %llu transfers (%.1f samples per transfer), %llu mag\n",
              static_cast<unsigned long long>(c.samples), static_cast<unsigned long long>(made),
              static_cast<unsigned long long>(c.transfers), frames_per_read,
              static_cast<unsigned long long>(c.mag_samples));
}

// The real i2c-dev backend between the driver and the model: the configuration program
// arrives as the datasheet says, every register read is one I2C_RDWR of a write message
// and a read message (the repeated start), and 10 s at 1125 Hz through the FIFO lose
// nothing.
TEST(Icm20948Driver, ThroughTheI2cDevBackend) {
  {
    Rig rig(still_motion(), config_at(100), {}, Backend::i2c_dev);
    ASSERT_TRUE(rig.run_until_streaming()) << rig.driver.status_message();
    EXPECT_EQ(listing(rig.recorder.writes), listing(datasheet_init_at_100hz()));
    EXPECT_TRUE(rig.adapter.violations().empty()) << rig.adapter.violations().front();
    EXPECT_EQ(rig.bus.counters().transfers, 0u);  // nothing went around the backend
    std::size_t combined = 0;
    for (const auto& t : rig.adapter.transfers()) {
      ASSERT_TRUE(t.size() == 1 || t.size() == 2);
      EXPECT_EQ(t[0].address, kIcm20948AddressAd0Low);
      EXPECT_EQ(t[0].flags, 0);
      if (t.size() == 2) {
        ++combined;
        EXPECT_EQ(t[1].flags, I2C_M_RD);
        EXPECT_EQ(t[0].length, 1);  // the register address, then the data
      }
    }
    EXPECT_GT(combined, 0u);
    EXPECT_EQ(rig.adapter.transfers().size(), rig.linux_bus->counters().transfers);
    EXPECT_EQ(rig.driver.counters().transfers, rig.linux_bus->counters().transfers);
  }
  {
    Rig rig(slow_tumble(0.5), config_at(1125), {}, Backend::i2c_dev);
    rig.line = std::move(gpio::make_virtual_line().line);
    ASSERT_TRUE(rig.line);
    ASSERT_TRUE(rig.run_until_streaming()) << rig.driver.status_message();
    rig.run_for(10 * kS);
    rig.flush();
    const auto& c = rig.driver.counters();
    EXPECT_EQ(c.samples, rig.model_samples_since_stream());
    EXPECT_EQ(c.transfer_errors, 0u);
    EXPECT_TRUE(rig.adapter.violations().empty());
    expect_contiguous(rig.samples, 1125.0);
    std::printf("i2c-dev backend, 10 s at 1125 Hz: %llu samples, %zu I2C_RDWR calls, %llu bytes read\n",
                static_cast<unsigned long long>(c.samples), rig.adapter.transfers().size(),
                static_cast<unsigned long long>(rig.linux_bus->counters().bytes_read));
  }
}

// A burst of no-acknowledge errors from the adapter (EREMOTEIO, as an I2C controller
// reports a NACK) reaches the driver through the backend's errno mapping, and it recovers.
TEST(Icm20948Driver, RecoversFromAdapterErrnosThroughTheI2cDevBackend) {
  Rig rig(still_motion(), config_at(100), {}, Backend::i2c_dev);
  ASSERT_TRUE(rig.run_until_streaming());
  rig.run_for(200 * kMs);
  // 5 in a row lose the device (max_consecutive_errors), 3 more fail the re-probes
  // (backoff 0.1 + 0.2 + 0.4 s), then it answers again.
  for (int i = 0; i < 8; ++i) rig.adapter.inject_errno(EREMOTEIO);
  rig.run_for(5 * kS);
  EXPECT_EQ(rig.driver.state(), Icm20948::State::streaming) << rig.driver.status_message();
  EXPECT_EQ(rig.driver.counters().transfer_errors, 8u);
  EXPECT_EQ(rig.driver.counters().resets, 1u);
  EXPECT_EQ(rig.linux_bus->counters().retries, 0u);  // a NACK is never retried by the bus
  EXPECT_EQ(rig.linux_bus->counters().no_ack, 8u);
  const std::size_t before = rig.samples.size();
  rig.run_for(1 * kS);
  EXPECT_NEAR(static_cast<double>(rig.samples.size() - before), 102.27, 2.0);
}

TEST(Icm20948Driver, FastInternalOscillatorLosesNothing) {
  // The internal oscillator may run ~1.5 % off (datasheet: over temperature): the chip's
  // samples come faster than 1125 Hz; edges still map one to one onto FIFO frames.
  Icm20948ModelOptions mo;
  mo.clock_error_ppm = 15'000;
  Rig rig(slow_tumble(0.5), config_at(1125), mo);
  ASSERT_TRUE(rig.run_until_streaming());
  rig.run_for(10 * kS);
  rig.flush();
  const auto& c = rig.driver.counters();
  EXPECT_EQ(c.samples, rig.model_samples_since_stream());
  EXPECT_EQ(c.missed_edges, 0u);
  EXPECT_EQ(c.fifo_overflows, 0u);
  for (std::size_t i = 1; i < rig.samples.size(); ++i)
    ASSERT_EQ(rig.samples[i].sequence, rig.samples[i - 1].sequence + 1);
  const double rate_hz = static_cast<double>(rig.samples.size() - 1) * 1e9 /
                         static_cast<double>(rig.samples.back().t_ns - rig.samples.front().t_ns);
  EXPECT_NEAR(rate_hz, 1125.0 * 1.015, 0.5);
  std::printf("1.5 %% fast clock: %llu samples, rate from timestamps %.2f Hz\n",
              static_cast<unsigned long long>(c.samples), rate_hz);
}

TEST(Icm20948Driver, DirectModeAt100HzThroughAVirtualLine) {
  Rig rig(slow_tumble(0.5), config_at(100));
  rig.line = std::move(gpio::make_virtual_line().line);
  ASSERT_TRUE(rig.run_until_streaming());
  rig.run_for(10 * kS);
  rig.flush();
  const auto& c = rig.driver.counters();
  EXPECT_FALSE(rig.driver.fifo_mode());
  EXPECT_EQ(c.samples, rig.model_samples_since_stream());
  EXPECT_EQ(c.skipped_samples, 0u);
  EXPECT_EQ(c.missed_edges, 0u);
  expect_contiguous(rig.samples, 1125.0 / 11.0);
  std::printf("direct 10 s at %.2f Hz: %llu samples, %llu transfers\n", rig.driver.odr_hz(),
              static_cast<unsigned long long>(c.samples), static_cast<unsigned long long>(c.transfers));
}

TEST(Icm20948Driver, FifoOverflowIsCountedAndShowsAsASequenceGap) {
  Rig rig(still_motion(), config_at(1125));
  ASSERT_TRUE(rig.run_until_streaming());
  rig.run_for(200 * kMs);
  const std::size_t before = rig.samples.size();
  // The reader stalls 50 ms: 56 samples, the 512-byte FIFO holds 22 frames of 23 bytes.
  for (int i = 0; i < 50; ++i) rig.step(kMs, false);
  rig.run_for(200 * kMs);
  rig.flush();
  const auto& c = rig.driver.counters();
  EXPECT_EQ(c.fifo_overflows, 1u);
  EXPECT_EQ(rig.driver.state(), Icm20948::State::streaming);
  ASSERT_GT(rig.samples.size(), before + 100);
  // What the sequence says was lost is what the model made and the driver did not deliver.
  std::uint64_t lost_by_sequence = 0;
  for (std::size_t i = 1; i < rig.samples.size(); ++i)
    lost_by_sequence += rig.samples[i].sequence - rig.samples[i - 1].sequence - 1;
  EXPECT_EQ(lost_by_sequence, rig.model_samples_since_stream() - c.samples);
  EXPECT_GE(lost_by_sequence, 50u);
  std::printf("overflow: %llu lost by sequence, model made %llu, delivered %llu\n",
              static_cast<unsigned long long>(lost_by_sequence),
              static_cast<unsigned long long>(rig.model_samples_since_stream()),
              static_cast<unsigned long long>(c.samples));
}

TEST(Icm20948Driver, LostEdgesAreCountedAndTheirFramesStillRead) {
  // A line that keeps 16 edges (the kernel's v1 line-event FIFO) read every 30 ms at
  // 1125 Hz (~34 edges): half are dropped. The 4096-byte FIFO holds the frames.
  Icm20948Config c = config_at(1125);
  c.fifo_size_bytes = 4096;
  Icm20948ModelOptions mo;
  mo.fifo_size_bytes = 4096;
  Rig rig(slow_tumble(1.0), c, mo);
  rig.line = std::move(gpio::make_virtual_line().line);
  ASSERT_TRUE(rig.run_until_streaming());
  for (int i = 0; i < 100; ++i) rig.step(30 * kMs);
  rig.run_for(100 * kMs);  // a prompt reader again: the last gap shows
  rig.flush();
  const auto& k = rig.driver.counters();
  EXPECT_EQ(k.samples, rig.model_samples_since_stream());
  EXPECT_GT(k.missed_edges, 1000u);
  EXPECT_EQ(k.fifo_overflows, 0u);
  expect_contiguous(rig.samples, 1125.0);
  std::printf("lost edges: %llu missed edges counted, %llu samples all delivered\n",
              static_cast<unsigned long long>(k.missed_edges), static_cast<unsigned long long>(k.samples));
}

// ---- Real time: the timer fallback -----------------------------------------------------

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kS + ts.tv_nsec;
}

TEST(Icm20948Driver, TimerLineFallbackInRealTime) {
  Icm20948Config c = config_at(100);
  c.edges_are_samples = false;
  Icm20948ModelOptions mo;
  mo.start_ns = monotonic_ns();
  Icm20948Model model(still_motion(), mo);
  i2c::SimulatedBus bus;
  ASSERT_TRUE(bus.attach(0x68, model));
  Icm20948 driver(bus, c);
  ASSERT_TRUE(driver.fifo_mode());
  gpio::TimerLineOpened timer = gpio::make_timer_line({driver.read_rate_hz()});
  ASSERT_TRUE(timer.line) << timer.message;
  std::vector<ImuSample> samples;
  const std::int64_t end = mo.start_ns + kS;
  std::int64_t streaming_at = 0;
  while (monotonic_ns() < end) {
    pollfd p{timer.line->fd(), POLLIN, 0};
    ::poll(&p, 1, 5);
    const gpio::EdgeRead r = timer.line->read_edges();
    const std::int64_t now = monotonic_ns();
    model.advance_to(now);
    driver.poll(now);
    driver.on_data_ready(r.edges, r.missed, now, samples);
    if (!streaming_at && driver.state() == Icm20948::State::streaming) streaming_at = now;
  }
  ASSERT_NE(streaming_at, 0) << driver.status_message();
  const double expected = (end - streaming_at) / 1e9 * driver.odr_hz();
  EXPECT_GT(static_cast<double>(samples.size()), 0.7 * expected);
  EXPECT_LT(static_cast<double>(samples.size()), 1.1 * expected);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    ASSERT_GT(samples[i].t_ns, samples[i - 1].t_ns);
    ASSERT_EQ(samples[i].sequence, samples[i - 1].sequence + 1);
  }
  ASSERT_FALSE(samples.empty());
  EXPECT_NEAR(samples.back().accel_mps2.norm(), kG, 0.01);
  std::printf("timer %.2f Hz: %zu samples in %.2f s of streaming (%.0f expected)\n", driver.read_rate_hz(),
              samples.size(), (end - streaming_at) / 1e9, expected);
}

}  // namespace
}  // namespace physiod::drivers::imu
