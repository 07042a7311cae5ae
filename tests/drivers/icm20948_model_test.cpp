// Tests of the ICM-20948 / AK09916 register-level model (drivers/imu/icm20948/
// icm20948_model.h) through its I2cDevice interface, as a driver would use it. Expected
// numbers are the datasheets' figures (ICM-20948 DS-000189 rev 1.3: 16384/8192/4096/2048
// LSB/g, 131/65.5/32.8/16.4 LSB/(deg/s), 333.87 LSB/degC + 21 degC, ODR = 1125/(1+div)
// Hz; AK09916: 0.15 uT/LSB little-endian) written out here, not taken from the model's
// headers, and known truths (a rigid tumble keeps |g| and |B|).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <type_traits>
#include <vector>

#include "drivers/i2c/simulated_bus.h"
#include "drivers/imu/icm20948/icm20948_model.h"
#include "drivers/imu/motion.h"

namespace physiod::drivers::imu {
namespace {

namespace icm = icm20948;
namespace ak = ak09916;
using icm::Bank0;
using icm::Bank2;
using icm::Bank3;

constexpr double kG = 9.80665;            // standard gravity, the datasheet's "g"
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr std::int64_t kMs = 1'000'000;   // ns
constexpr std::int64_t kS = 1'000'000'000;  // ns

MotionTrajectory constant_motion(Eigen::Vector3d f_mps2, Eigen::Vector3d w_rps, Eigen::Vector3d b_uT = {25, 0, -43.30127},
                                 double temp_c = 25.0) {
  return [=](double) { return MotionState{f_mps2, w_rps, b_uT, temp_c}; };
}

// Host-side register access over the model's I2cDevice interface.
void write(Icm20948Model& m, std::uint8_t reg, std::uint8_t v) {
  const std::uint8_t bytes[2] = {reg, v};
  ASSERT_TRUE(m.on_write(bytes)) << "write reg " << int(reg);
}
template <typename R>
  requires std::is_enum_v<R>
void write(Icm20948Model& m, R reg, std::uint8_t v) {
  write(m, icm::value(reg), v);
}
std::vector<std::uint8_t> read(Icm20948Model& m, std::uint8_t reg, std::size_t n) {
  const std::uint8_t out[1] = {reg};
  std::vector<std::uint8_t> in(n);
  EXPECT_TRUE(m.on_write(out));
  EXPECT_TRUE(m.on_read(in));
  return in;
}
template <typename R>
std::uint8_t read1(Icm20948Model& m, R reg) {
  return read(m, icm::value(reg), 1)[0];
}
template <typename R>
std::int16_t read_be16(Icm20948Model& m, R reg_h) {
  const auto b = read(m, icm::value(reg_h), 2);
  return static_cast<std::int16_t>((b[0] << 8) | b[1]);
}
void select(Icm20948Model& m, int bank) { write(m, 0x7F, static_cast<std::uint8_t>(bank << 4)); }

// Wake with the auto clock and pick full scales (bank 2), back in bank 0.
void configure(Icm20948Model& m, int accel_fs_sel, int gyro_fs_sel, std::uint8_t gyro_div = 0,
               std::uint16_t accel_div = 0) {
  write(m, Bank0::PWR_MGMT_1, 0x01);
  select(m, 2);
  write(m, Bank2::GYRO_SMPLRT_DIV, gyro_div);
  write(m, Bank2::GYRO_CONFIG_1, static_cast<std::uint8_t>((gyro_fs_sel << 1) | 0x01));
  write(m, Bank2::ACCEL_SMPLRT_DIV_1, static_cast<std::uint8_t>(accel_div >> 8));
  write(m, Bank2::ACCEL_SMPLRT_DIV_2, static_cast<std::uint8_t>(accel_div & 0xFF));
  write(m, Bank2::ACCEL_CONFIG, static_cast<std::uint8_t>((accel_fs_sel << 1) | 0x01));
  select(m, 0);
}

// One base period of the 1125 Hz clock, rounded up to whole ns.
constexpr std::int64_t kBaseTick_ns = (kS + 1124) / 1125;

TEST(Icm20948Model, ResetDefaultsAndNoDataWhileAsleep) {
  Icm20948Model m(still_motion());
  EXPECT_EQ(read1(m, Bank0::WHO_AM_I), 0xEA);
  EXPECT_EQ(read1(m, Bank0::PWR_MGMT_1), 0x41);  // SLEEP + CLKSEL auto
  EXPECT_EQ(read1(m, Bank0::LP_CONFIG), 0x40);
  EXPECT_EQ(read1(m, Bank0::USER_CTRL), 0x00);
  EXPECT_EQ(read1(m, Bank0::PWR_MGMT_2), 0x00);
  EXPECT_EQ(read1(m, Bank0::REG_BANK_SEL), 0x00);
  select(m, 2);
  EXPECT_EQ(read1(m, Bank2::GYRO_SMPLRT_DIV), 0x00);
  EXPECT_EQ(read1(m, Bank2::GYRO_CONFIG_1), 0x01);
  EXPECT_EQ(read1(m, Bank2::ACCEL_CONFIG), 0x01);
  select(m, 3);
  EXPECT_EQ(read1(m, Bank3::I2C_SLV0_CTRL), 0x00);
  select(m, 0);

  m.advance_to(1 * kS);
  EXPECT_EQ(m.counters().samples, 0u);
  EXPECT_EQ(read_be16(m, Bank0::ACCEL_ZOUT_H), 0);
  EXPECT_EQ(read1(m, Bank0::INT_STATUS_1), 0);
}

TEST(Icm20948Model, DeviceResetSelfClearsAndRestoresDefaults) {
  Icm20948Model m(still_motion());
  configure(m, 3, 3, 9);
  select(m, 2);
  EXPECT_EQ(read1(m, Bank2::GYRO_CONFIG_1), 0x07);
  write(m, 0x7F, 0x00);
  write(m, Bank0::USER_CTRL, 0x20);
  write(m, Bank0::PWR_MGMT_1, 0x80);  // DEVICE_RESET
  EXPECT_EQ(read1(m, Bank0::PWR_MGMT_1), 0x41) << "DEVICE_RESET self-clears, the chip is asleep";
  EXPECT_EQ(read1(m, Bank0::USER_CTRL), 0x00);
  select(m, 2);
  EXPECT_EQ(read1(m, Bank2::GYRO_CONFIG_1), 0x01);
  EXPECT_EQ(read1(m, Bank2::GYRO_SMPLRT_DIV), 0x00);
  EXPECT_EQ(m.counters().resets, 1u);
  m.advance_to(100 * kMs);
  EXPECT_EQ(m.counters().samples, 0u);
}

TEST(Icm20948Model, BanksAndAutoIncrement) {
  Icm20948Model m(still_motion());
  // Burst read from WHO_AM_I: 0x00 WHO_AM_I, 0x01-0x02 reserved, 0x03 USER_CTRL, 0x04
  // reserved, 0x05 LP_CONFIG, 0x06 PWR_MGMT_1.
  EXPECT_EQ(read(m, 0x00, 7), (std::vector<std::uint8_t>{0xEA, 0, 0, 0, 0, 0x40, 0x41}));
  // Bank 2: a two-byte write auto-increments ACCEL_SMPLRT_DIV_1 -> _2.
  write(m, 0x7F, 0x20);
  EXPECT_EQ(m.bank(), icm::Bank::USER_BANK_2);
  const std::uint8_t burst[3] = {0x10, 0x01, 0x23};
  ASSERT_TRUE(m.on_write(burst));
  EXPECT_EQ(read(m, 0x10, 2), (std::vector<std::uint8_t>{0x01, 0x23}));
  EXPECT_EQ(read1(m, Bank2::REG_BANK_SEL), 0x20) << "REG_BANK_SEL reads back in every bank";
  EXPECT_EQ(read1(m, Bank2::GYRO_SMPLRT_DIV), 0x00) << "0x00 in bank 2 is not WHO_AM_I";
  write(m, 0x7F, 0x00);
  EXPECT_EQ(read1(m, Bank0::INT_ENABLE), 0x00) << "0x10 in bank 0 is INT_ENABLE, untouched by the bank-2 write";
  EXPECT_EQ(read1(m, Bank0::WHO_AM_I), 0xEA);
  // 1125 / (1 + 0x123) Hz from the two registers.
  EXPECT_NEAR(m.accel_odr_hz(), 1125.0 / (1 + 0x123), 1e-9);
}

TEST(Icm20948Model, AccelQuantisedForEachFullScale) {
  const double lsb_per_g[4] = {16384, 8192, 4096, 2048};
  for (int fs = 0; fs < 4; ++fs) {
    Icm20948Model m(constant_motion({0.5 * kG, -0.25 * kG, 1.0 * kG}, {0, 0, 0}));
    configure(m, fs, 0);
    m.advance_to(kBaseTick_ns);
    ASSERT_EQ(m.counters().samples, 1u);
    EXPECT_EQ(read_be16(m, Bank0::ACCEL_XOUT_H), std::lround(0.5 * lsb_per_g[fs])) << "fs " << fs;
    EXPECT_EQ(read_be16(m, Bank0::ACCEL_YOUT_H), std::lround(-0.25 * lsb_per_g[fs])) << "fs " << fs;
    EXPECT_EQ(read_be16(m, Bank0::ACCEL_ZOUT_H), std::lround(lsb_per_g[fs])) << "fs " << fs;
  }
  // 1 g on z: 16384 at +-2 g, 2048 at +-16 g (the datasheet's table).
  Icm20948Model m2(still_motion());
  configure(m2, 0, 0);
  m2.advance_to(kBaseTick_ns);
  EXPECT_EQ(read_be16(m2, Bank0::ACCEL_ZOUT_H), 16384);
  Icm20948Model m16(still_motion());
  configure(m16, 3, 0);
  m16.advance_to(kBaseTick_ns);
  EXPECT_EQ(read_be16(m16, Bank0::ACCEL_ZOUT_H), 2048);
}

TEST(Icm20948Model, GyroQuantisedForEachFullScaleAndSaturates) {
  const double lsb_per_dps[4] = {131, 65.5, 32.8, 16.4};
  for (int fs = 0; fs < 4; ++fs) {
    Icm20948Model m(constant_motion({0, 0, kG}, {100 * kDegToRad, -20 * kDegToRad, 1 * kDegToRad}));
    configure(m, 0, fs);
    m.advance_to(kBaseTick_ns);
    EXPECT_EQ(read_be16(m, Bank0::GYRO_XOUT_H), std::lround(100 * lsb_per_dps[fs])) << "fs " << fs;
    EXPECT_EQ(read_be16(m, Bank0::GYRO_YOUT_H), std::lround(-20 * lsb_per_dps[fs])) << "fs " << fs;
    EXPECT_EQ(read_be16(m, Bank0::GYRO_ZOUT_H), std::lround(1 * lsb_per_dps[fs])) << "fs " << fs;
  }
  Icm20948Model m(constant_motion({0, 0, kG}, {100 * kDegToRad, 0, 0}));
  configure(m, 0, 0);
  m.advance_to(kBaseTick_ns);
  EXPECT_EQ(read_be16(m, Bank0::GYRO_XOUT_H), 13100) << "100 deg/s at +-250 deg/s";

  // Beyond full scale: saturated at the int16 limits.
  Icm20948Model sat(constant_motion({3 * kG, -3 * kG, 0}, {300 * kDegToRad, -300 * kDegToRad, 0}));
  configure(sat, 0, 0);
  sat.advance_to(kBaseTick_ns);
  EXPECT_EQ(read_be16(sat, Bank0::ACCEL_XOUT_H), 32767);
  EXPECT_EQ(read_be16(sat, Bank0::ACCEL_YOUT_H), -32768);
  EXPECT_EQ(read_be16(sat, Bank0::GYRO_XOUT_H), 32767);
  EXPECT_EQ(read_be16(sat, Bank0::GYRO_YOUT_H), -32768);
}

TEST(Icm20948Model, TemperatureFromTheDatasheetFormula) {
  Icm20948Model m(constant_motion({0, 0, kG}, {0, 0, 0}, {0, 0, 0}, 30.0));
  configure(m, 0, 0);
  m.advance_to(kBaseTick_ns);
  const std::int16_t raw = read_be16(m, Bank0::TEMP_OUT_H);
  EXPECT_EQ(raw, std::lround((30.0 - 21.0) * 333.87));  // 3004.83 -> 3005
  EXPECT_NEAR(raw / 333.87 + 21.0, 30.0, 0.5 / 333.87);
}

TEST(Icm20948Model, OdrFromTheDividers) {
  {  // div 0: 1125 Hz, 1125 samples in 1 s, edges 1/1125 s apart.
    Icm20948Model m(still_motion());
    std::vector<std::int64_t> edges;
    m.set_data_ready_callback([&](std::int64_t t) { edges.push_back(t); });
    configure(m, 0, 0, 0);
    write(m, Bank0::INT_ENABLE_1, 0x01);
    m.advance_to(1 * kS);
    EXPECT_EQ(m.counters().samples, 1125u);
    ASSERT_EQ(edges.size(), 1125u);
    EXPECT_NEAR(double(edges.back() - edges.front()) / 1124, 1e9 / 1125, 1.0);
    std::printf("div 0: %llu samples in 1 s, mean period %.3f ns\n",
                static_cast<unsigned long long>(m.counters().samples), double(edges.back() - edges.front()) / 1124);
  }
  {  // div 9: 112.5 Hz, 1125 samples in 10 s.
    Icm20948Model m(still_motion());
    std::vector<std::int64_t> edges;
    m.set_data_ready_callback([&](std::int64_t t) { edges.push_back(t); });
    configure(m, 0, 0, 9);
    write(m, Bank0::INT_ENABLE_1, 0x01);
    m.advance_to(10 * kS);
    EXPECT_EQ(m.counters().samples, 1125u);
    ASSERT_GE(edges.size(), 2u);
    EXPECT_NEAR(double(edges[1] - edges[0]), 1e9 / 112.5, 1.0);
    EXPECT_NEAR(m.gyro_odr_hz(), 112.5, 1e-9);
  }
  {  // accel at its own rate (div 10: 1125/11 Hz) while the gyro runs at 1125 Hz.
    Icm20948Model m(still_motion());
    configure(m, 0, 0, 0, 10);
    m.advance_to(1 * kS);
    EXPECT_EQ(m.counters().samples, 1125u);
    EXPECT_EQ(m.counters().accel_samples, 102u);  // floor(1125 / 11)
  }
  {  // gyro off (PWR_MGMT_2 DISABLE_GYRO): the accelerometer's ticks are the samples.
    Icm20948Model m(still_motion());
    configure(m, 0, 0, 0, 4);
    write(m, Bank0::PWR_MGMT_2, 0x07);
    m.advance_to(1 * kS);
    EXPECT_EQ(m.counters().samples, 225u);  // 1125 / 5
  }
  {  // both off: no samples.
    Icm20948Model m(still_motion());
    configure(m, 0, 0);
    write(m, Bank0::PWR_MGMT_2, 0x3F);
    m.advance_to(1 * kS);
    EXPECT_EQ(m.counters().samples, 0u);
  }
  {  // a clock 1 % fast gives 1136 samples in 1 s (1125 * 1.01 = 1136.25).
    Icm20948ModelOptions o;
    o.clock_error_ppm = 10'000;
    Icm20948Model m(still_motion(), o);
    configure(m, 0, 0);
    m.advance_to(1 * kS);
    EXPECT_EQ(m.counters().samples, 1136u);
  }
  {  // sleeping again stops the samples.
    Icm20948Model m(still_motion());
    configure(m, 0, 0);
    m.advance_to(kS / 2);
    write(m, Bank0::PWR_MGMT_1, 0x41);
    m.advance_to(1 * kS);
    EXPECT_EQ(m.counters().samples, 562u);  // floor(0.5 * 1125)
  }
}

TEST(Icm20948Model, RawDataReadyStatusAndInterruptPin) {
  Icm20948Model m(still_motion());
  int edges = 0;
  m.set_data_ready_callback([&](std::int64_t) { ++edges; });
  configure(m, 0, 0);
  m.advance_to(10 * kBaseTick_ns);
  EXPECT_EQ(edges, 0) << "no callback while INT_ENABLE_1 is 0";
  EXPECT_EQ(read1(m, Bank0::INT_STATUS_1), 0x01);
  EXPECT_EQ(read1(m, Bank0::INT_STATUS_1), 0x00) << "cleared by its read";

  // Pulse mode (default): an edge per sample.
  write(m, Bank0::INT_ENABLE_1, 0x01);
  m.advance_to(20 * kBaseTick_ns);
  EXPECT_EQ(edges, 10);

  // Latched: one edge until the status is read.
  EXPECT_EQ(read1(m, Bank0::INT_STATUS_1), 0x01);
  write(m, Bank0::INT_PIN_CFG, 0x20);
  m.advance_to(30 * kBaseTick_ns);
  EXPECT_EQ(edges, 11);
  EXPECT_EQ(read1(m, Bank0::INT_STATUS_1), 0x01);
  for (int i = 31; i <= 40; ++i) {
    m.advance_to(i * kBaseTick_ns);
    EXPECT_EQ(read1(m, Bank0::INT_STATUS_1), 0x01);
  }
  EXPECT_EQ(edges, 21);

  // Latching with a status pending raises the pin: an edge at the write.
  m.advance_to(41 * kBaseTick_ns);
  EXPECT_EQ(edges, 22);
  write(m, Bank0::INT_PIN_CFG, 0x00);  // pulse mode, the status left pending
  m.advance_to(42 * kBaseTick_ns);
  EXPECT_EQ(edges, 23);
  write(m, Bank0::INT_PIN_CFG, 0x20);
  EXPECT_EQ(edges, 24);
  EXPECT_EQ(read1(m, Bank0::INT_STATUS_1), 0x01);

  // INT_ANYRD_2CLEAR: reading WHO_AM_I clears INT_STATUS_1 too.
  write(m, Bank0::INT_PIN_CFG, 0x30);
  m.advance_to(43 * kBaseTick_ns);
  EXPECT_EQ(edges, 25);
  EXPECT_EQ(read1(m, Bank0::WHO_AM_I), 0xEA);
  EXPECT_EQ(read1(m, Bank0::INT_STATUS_1), 0x00);
  m.advance_to(44 * kBaseTick_ns);
  EXPECT_EQ(edges, 26) << "the pin was released by the WHO_AM_I read";
}

// A motion whose FIFO bytes are all distinct: at +-2 g / +-250 dps accel (8192, -4096,
// 16384) = 20 00 F0 00 40 00, gyro (1310, -2620, 3930) = 05 1E F5 C4 0F 5A, temp (21 degC) = 00 00.
MotionTrajectory fifo_motion() {
  return constant_motion({0.5 * kG, -0.25 * kG, kG}, {10 * kDegToRad, -20 * kDegToRad, 30 * kDegToRad}, {0, 0, 0}, 21.0);
}
const std::vector<std::uint8_t> kRecord14 = {0x20, 0x00, 0xF0, 0x00, 0x40, 0x00, 0x05,
                                             0x1E, 0xF5, 0xC4, 0x0F, 0x5A, 0x00, 0x00};

TEST(Icm20948Model, FifoOrderAndCount) {
  Icm20948Model m(fifo_motion());
  configure(m, 0, 0);
  write(m, Bank0::FIFO_EN_2, 0x1F);  // accel, gyro z/y/x, temp
  write(m, Bank0::USER_CTRL, 0x40);  // FIFO_EN
  m.advance_to(3 * kBaseTick_ns);
  EXPECT_EQ(read(m, icm::value(Bank0::FIFO_COUNTH), 2), (std::vector<std::uint8_t>{0x00, 42}));
  EXPECT_EQ(read(m, icm::value(Bank0::FIFO_R_W), 14), kRecord14) << "a FIFO_R_W burst pops without incrementing";
  EXPECT_EQ(m.fifo_count(), 28);

  // FIFO_COUNTL is the value latched by the last FIFO_COUNTH read.
  EXPECT_EQ(read1(m, Bank0::FIFO_COUNTH), 0x00);  // latches 28
  m.advance_to(4 * kBaseTick_ns);                 // 42 now
  EXPECT_EQ(read1(m, Bank0::FIFO_COUNTL), 28);
  EXPECT_EQ(read(m, icm::value(Bank0::FIFO_COUNTH), 2), (std::vector<std::uint8_t>{0x00, 42}));

  // Gyro only: 6-byte records, gyro x first.
  write(m, Bank0::FIFO_RST, 0x1F);
  write(m, Bank0::FIFO_RST, 0x00);
  EXPECT_EQ(m.fifo_count(), 0);
  write(m, Bank0::FIFO_EN_2, 0x0E);
  m.advance_to(5 * kBaseTick_ns);
  EXPECT_EQ(read(m, icm::value(Bank0::FIFO_R_W), 6), std::vector<std::uint8_t>(kRecord14.begin() + 6, kRecord14.begin() + 12));
  // Empty: the last byte read repeats.
  EXPECT_EQ(read1(m, Bank0::FIFO_R_W), 0x5A);
}

TEST(Icm20948Model, FifoCountAbove255UsesCountH) {
  Icm20948Model m(fifo_motion());
  configure(m, 0, 0);
  write(m, Bank0::FIFO_EN_2, 0x1F);
  write(m, Bank0::USER_CTRL, 0x40);
  m.advance_to(30 * kBaseTick_ns);  // 30 * 14 = 420 = 0x1A4
  EXPECT_EQ(read(m, icm::value(Bank0::FIFO_COUNTH), 2), (std::vector<std::uint8_t>{0x01, 0xA4}));
}

TEST(Icm20948Model, FifoOverflowStreamOverwritesOldest) {
  Icm20948Model m(fifo_motion());
  configure(m, 0, 0);
  write(m, Bank0::FIFO_EN_2, 0x1E);  // 12-byte records
  write(m, Bank0::USER_CTRL, 0x40);
  m.advance_to(42 * kBaseTick_ns);  // 504 bytes: fits in 512
  EXPECT_EQ(m.counters().fifo_overflows, 0u);
  EXPECT_EQ(read1(m, Bank0::INT_STATUS_2), 0x00);
  m.advance_to(50 * kBaseTick_ns);  // 600 bytes written
  EXPECT_EQ(m.fifo_count(), 512);
  EXPECT_EQ(m.counters().fifo_overflows, 8u);
  EXPECT_EQ(read1(m, Bank0::INT_STATUS_2) & 0x01, 0x01) << "FIFO_OVERFLOW_INT";
  EXPECT_EQ(read1(m, Bank0::INT_STATUS_2), 0x00);
  // The oldest 88 bytes are gone: the FIFO starts at byte 88 % 12 = 4 of a record.
  EXPECT_EQ(read(m, icm::value(Bank0::FIFO_R_W), 3), (std::vector<std::uint8_t>{0x40, 0x00, 0x05}));
}

TEST(Icm20948Model, FifoOverflowSnapshotKeepsTheFirst) {
  Icm20948Model m(fifo_motion());
  configure(m, 0, 0);
  write(m, Bank0::FIFO_MODE, 0x1F);  // snapshot
  write(m, Bank0::FIFO_EN_2, 0x1E);
  write(m, Bank0::USER_CTRL, 0x40);
  m.advance_to(50 * kBaseTick_ns);
  EXPECT_EQ(m.fifo_count(), 512);
  EXPECT_EQ(m.counters().fifo_overflows, 8u);
  EXPECT_EQ(read(m, icm::value(Bank0::FIFO_R_W), 12), std::vector<std::uint8_t>(kRecord14.begin(), kRecord14.begin() + 12));
}

TEST(Icm20948Model, FifoResetHoldsEmptyAndOptionalSize) {
  Icm20948Model m(fifo_motion());
  configure(m, 0, 0);
  write(m, Bank0::FIFO_EN_2, 0x1E);
  write(m, Bank0::USER_CTRL, 0x40);
  m.advance_to(5 * kBaseTick_ns);
  write(m, Bank0::FIFO_RST, 0x1F);
  m.advance_to(10 * kBaseTick_ns);
  EXPECT_EQ(m.fifo_count(), 0) << "held empty while FIFO_RESET is asserted";
  write(m, Bank0::FIFO_RST, 0x00);
  m.advance_to(11 * kBaseTick_ns);
  EXPECT_EQ(m.fifo_count(), 12);

  Icm20948ModelOptions o;
  o.fifo_size_bytes = 4096;
  Icm20948Model big(fifo_motion(), o);
  configure(big, 0, 0);
  write(big, Bank0::FIFO_EN_2, 0x1E);
  write(big, Bank0::USER_CTRL, 0x40);
  big.advance_to(400 * kBaseTick_ns);
  EXPECT_EQ(big.fifo_count(), 4096);
  EXPECT_EQ(read(big, icm::value(Bank0::FIFO_COUNTH), 2), (std::vector<std::uint8_t>{0x10, 0x00}));
}

// The I2C master set up as drivers do: wake, I2C_MST_EN, slave 4 writes CNTL2 = 100 Hz,
// slave 0 reads ST1..ST2 (9 bytes) at every sample.
void start_magnetometer(Icm20948Model& m, std::uint8_t slave0_reg = 0x10, std::uint8_t slave0_len = 9) {
  configure(m, 0, 0);
  write(m, Bank0::USER_CTRL, 0x20);  // I2C_MST_EN
  select(m, 3);
  write(m, Bank3::I2C_SLV4_ADDR, 0x0C);  // write
  write(m, Bank3::I2C_SLV4_REG, 0x31);   // CNTL2
  write(m, Bank3::I2C_SLV4_DO, 0x08);    // continuous 100 Hz
  write(m, Bank3::I2C_SLV4_CTRL, 0x80);
  select(m, 0);
  m.advance_to(m.now_ns() + 2 * kBaseTick_ns);
  EXPECT_EQ(read1(m, Bank0::I2C_MST_STATUS) & 0x40, 0x40) << "I2C_SLV4_DONE";
  select(m, 3);
  write(m, Bank3::I2C_SLV0_ADDR, 0x8C);  // RNW | 0x0C
  write(m, Bank3::I2C_SLV0_REG, slave0_reg);
  write(m, Bank3::I2C_SLV0_CTRL, static_cast<std::uint8_t>(0x80 | slave0_len));
  select(m, 0);
}

TEST(Icm20948Model, Slave4WritesAndReadsTheMagnetometer) {
  Icm20948Model m(still_motion());
  configure(m, 0, 0);
  write(m, Bank0::USER_CTRL, 0x20);
  select(m, 3);
  write(m, Bank3::I2C_SLV4_ADDR, 0x8C);  // read
  write(m, Bank3::I2C_SLV4_REG, 0x01);   // WIA2
  write(m, Bank3::I2C_SLV4_CTRL, 0x80);
  select(m, 0);
  EXPECT_EQ(read1(m, Bank0::I2C_MST_STATUS), 0x00) << "not done before the master's next cycle";
  m.advance_to(m.now_ns() + kBaseTick_ns);
  EXPECT_EQ(read1(m, Bank0::I2C_MST_STATUS), 0x40);
  EXPECT_EQ(read1(m, Bank0::I2C_MST_STATUS), 0x00) << "cleared by its read";
  select(m, 3);
  EXPECT_EQ(read1(m, Bank3::I2C_SLV4_DI), 0x09) << "AK09916 device id";
  EXPECT_EQ(read1(m, Bank3::I2C_SLV4_CTRL) & 0x80, 0) << "I2C_SLV4_EN clears when done";
  select(m, 0);

  start_magnetometer(m);
  EXPECT_EQ(m.ak09916().mode(), ak::Mode::CONTINUOUS_100HZ);
}

TEST(Icm20948Model, Slave0MirrorsTheMagnetometer) {
  const Eigen::Vector3d field_uT(25.0, -12.0, -43.30127);
  Icm20948Model m(still_motion(field_uT));
  // At each sample (the data-ready callback), count those whose mirrored ST1 shows DRDY.
  int drdy = 0;
  m.set_data_ready_callback([&](std::int64_t) {
    if (m.peek(Bank0::EXT_SLV_SENS_DATA_00) & 0x01) ++drdy;
  });
  start_magnetometer(m);
  write(m, Bank0::INT_ENABLE_1, 0x01);
  m.advance_to(m.now_ns() + 1 * kS);
  const std::vector<std::uint8_t> ext = read(m, icm::value(Bank0::EXT_SLV_SENS_DATA_00), 9);
  std::printf("slave 0: %d samples with DRDY in 1 s (AK09916 at 100 Hz)\n", drdy);
  EXPECT_NEAR(drdy, 100, 1);
  // HXL..HZH little-endian at 0.15 uT/LSB; the AK09916's y and z point opposite to the
  // accel/gyro's inside the ICM-20948.
  const auto le16 = [&](int i) { return static_cast<std::int16_t>(ext[i] | (ext[i + 1] << 8)); };
  EXPECT_EQ(le16(1), std::lround(25.0 / 0.15));
  EXPECT_EQ(le16(3), std::lround(12.0 / 0.15));
  EXPECT_EQ(le16(5), std::lround(43.30127 / 0.15));
  EXPECT_NEAR(le16(1) * 0.15, field_uT.x(), 0.075);
  EXPECT_NEAR(-le16(3) * 0.15, field_uT.y(), 0.075);
  EXPECT_NEAR(-le16(5) * 0.15, field_uT.z(), 0.075);
  EXPECT_EQ(ext[8] & 0x08, 0) << "no HOFL";
  EXPECT_EQ(read1(m, Bank0::I2C_MST_STATUS), 0x00) << "no NACK";
  EXPECT_EQ(m.ak09916().counters().overruns, 0u) << "ST2 is read every sample";
}

TEST(Icm20948Model, Slave0IntoTheFifo) {
  Icm20948Model m(still_motion({25.0, 0.0, 0.0}));
  start_magnetometer(m, 0x11, 8);  // HXL..ST2 (8 bytes)
  write(m, Bank0::FIFO_EN_2, 0x00);
  write(m, Bank0::FIFO_EN_1, 0x01);  // SLV_0_FIFO_EN
  write(m, Bank0::USER_CTRL, 0x60);  // FIFO_EN | I2C_MST_EN
  m.advance_to(m.now_ns() + 20 * kMs);
  const int count = m.fifo_count();
  ASSERT_GE(count, 8);
  EXPECT_EQ(count % 8, 0);
  const auto all = read(m, icm::value(Bank0::FIFO_R_W), static_cast<std::size_t>(count));
  const std::vector<std::uint8_t> rec(all.end() - 8, all.end());  // the latest: after the first measurement
  EXPECT_EQ(rec[7] & 0x08, 0x00) << "ST2 last";
  EXPECT_EQ(static_cast<std::int16_t>(rec[0] | (rec[1] << 8)), std::lround(25.0 / 0.15));
}

TEST(Icm20948Model, BypassPutsTheMagnetometerOnTheHostBus) {
  Icm20948Model m(still_motion({0.0, 30.0, 0.0}));
  i2c::SimulatedBus bus;
  ASSERT_TRUE(bus.attach(0x69, m));
  ASSERT_TRUE(bus.attach(0x0C, m.ak09916()));
  const std::uint8_t wia[1] = {0x00};
  std::uint8_t id[2] = {};
  EXPECT_EQ(bus.write_read(0x0C, wia, id).error, i2c::I2cError::no_ack) << "behind the ICM until bypass";

  const std::uint8_t wake[2] = {0x06, 0x01};
  ASSERT_TRUE(bus.write(0x69, wake));
  const std::uint8_t bypass[2] = {0x0F, 0x02};
  ASSERT_TRUE(bus.write(0x69, bypass));
  ASSERT_TRUE(bus.write_read(0x0C, wia, id));
  EXPECT_EQ(id[0], 0x48);
  EXPECT_EQ(id[1], 0x09);

  // Single measurement: DRDY within the measurement time, then back to power-down.
  const std::uint8_t single[2] = {0x31, 0x01};
  ASSERT_TRUE(bus.write(0x0C, single));
  m.advance_to(10 * kMs);
  const std::uint8_t st1[1] = {0x10};
  std::uint8_t data[9] = {};
  ASSERT_TRUE(bus.write_read(0x0C, st1, data));
  EXPECT_EQ(data[0] & 0x01, 0x01);
  EXPECT_EQ(static_cast<std::int16_t>(data[3] | (data[4] << 8)), -200) << "30 uT on +y reads -200 LSB on the AK's y";
  EXPECT_EQ(m.ak09916().mode(), ak::Mode::POWER_DOWN);
  std::uint8_t again[1] = {};
  ASSERT_TRUE(bus.write_read(0x0C, st1, again));
  EXPECT_EQ(again[0] & 0x01, 0x00) << "ST2 read cleared DRDY";

  // I2C_MST_EN takes it off the host bus again.
  const std::uint8_t master[2] = {0x03, 0x20};
  ASSERT_TRUE(bus.write(0x69, master));
  EXPECT_EQ(bus.write_read(0x0C, wia, id).error, i2c::I2cError::no_ack);
}

// The AK09916 on its own (bypass), register-level.
struct BypassedAk {
  Icm20948Model icm;
  explicit BypassedAk(MotionTrajectory motion) : icm(std::move(motion)) {
    write(icm, Bank0::INT_PIN_CFG, 0x02);
  }
  Ak09916Model& ak() { return icm.ak09916(); }
  void put(std::uint8_t reg, std::uint8_t v) {
    const std::uint8_t b[2] = {reg, v};
    ASSERT_TRUE(ak().on_write(b));
  }
  std::vector<std::uint8_t> get(std::uint8_t reg, std::size_t n) {
    const std::uint8_t r[1] = {reg};
    std::vector<std::uint8_t> out(n);
    EXPECT_TRUE(ak().on_write(r));
    EXPECT_TRUE(ak().on_read(out));
    return out;
  }
};

TEST(Ak09916Model, ContinuousRateOverrunAndOverflow) {
  BypassedAk a(still_motion());
  a.put(0x31, 0x08);  // 100 Hz
  a.icm.advance_to(1 * kS);
  EXPECT_EQ(a.ak().counters().measurements, 100u);
  // Not read for 1 s: DRDY and DOR.
  EXPECT_EQ(a.get(0x10, 1)[0], 0x03);
  const auto burst = a.get(0x10, 9);  // ST1..ST2 ends the read
  EXPECT_EQ(a.get(0x10, 1)[0], 0x00) << "ST2 cleared DRDY and DOR";
  EXPECT_EQ(burst[8] & 0x08, 0x00);
  a.icm.advance_to(1 * kS + 10 * kMs);
  EXPECT_EQ(a.get(0x10, 1)[0], 0x01) << "the next measurement";

  // Data protection: HXL read starts a read, a measurement completing meanwhile waits
  // for ST2.
  a.get(0x11, 2);
  a.icm.advance_to(1 * kS + 20 * kMs);
  EXPECT_EQ(a.get(0x18, 1)[0] & 0x08, 0x00);  // ST2 ends it, latching the waiting one
  EXPECT_EQ(a.get(0x10, 1)[0] & 0x01, 0x01);

  // A field beyond the range: HOFL in ST2 (|Hx|+|Hy|+|Hz| > 4912 uT).
  BypassedAk big(still_motion({5000.0, 0.0, 0.0}));
  big.put(0x31, 0x08);
  big.icm.advance_to(10 * kMs);
  const auto st = big.get(0x10, 9);
  EXPECT_EQ(st[8] & 0x08, 0x08);
  EXPECT_EQ(static_cast<std::int16_t>(st[1] | (st[2] << 8)), 32752) << "saturated at +-32752 (4912 uT)";

  // SRST: back to power-down, ids intact.
  a.put(0x32, 0x01);
  EXPECT_EQ(a.ak().mode(), ak::Mode::POWER_DOWN);
  EXPECT_EQ(a.get(0x31, 1)[0], 0x00);
  EXPECT_EQ(a.get(0x00, 2), (std::vector<std::uint8_t>{0x48, 0x09}));
}

TEST(Icm20948ModelFaults, NoAckAndTimeoutForTheNextTransfers) {
  Icm20948Model m(still_motion());
  i2c::SimulatedBus bus;
  ASSERT_TRUE(bus.attach(0x68, m));
  m.fail_next_no_ack(2);
  const std::uint8_t who[1] = {0x00};
  std::uint8_t id[1] = {};
  EXPECT_EQ(bus.write_read(0x68, who, id).error, i2c::I2cError::no_ack);
  EXPECT_EQ(bus.write_read(0x68, who, id).error, i2c::I2cError::no_ack);
  ASSERT_TRUE(bus.write_read(0x68, who, id));
  EXPECT_EQ(id[0], 0xEA);
  m.fail_next_timeout(1);
  EXPECT_EQ(bus.write_read(0x68, who, id).error, i2c::I2cError::timeout);
  EXPECT_TRUE(bus.write_read(0x68, who, id));
  EXPECT_EQ(m.counters().transfers, 5u);
  EXPECT_EQ(m.counters().refused_transfers, 3u);
}

TEST(Icm20948ModelFaults, StuckUntilReleased) {
  Icm20948Model m(still_motion());
  m.set_stuck(true);
  const std::uint8_t who[1] = {0x00};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(m.on_write(who).error, i2c::I2cError::timeout);
  m.set_stuck(false);
  EXPECT_EQ(read1(m, Bank0::WHO_AM_I), 0xEA);
}

TEST(Icm20948ModelFaults, WrongWhoAmISurvivesReset) {
  Icm20948Model m(still_motion());
  m.set_who_am_i(0xE1);
  EXPECT_EQ(read1(m, Bank0::WHO_AM_I), 0xE1);
  write(m, Bank0::PWR_MGMT_1, 0x80);
  EXPECT_EQ(read1(m, Bank0::WHO_AM_I), 0xE1);
  m.set_who_am_i(std::nullopt);
  EXPECT_EQ(read1(m, Bank0::WHO_AM_I), 0xEA);
}

TEST(Icm20948ModelFaults, SpontaneousResetRestoresDefaults) {
  Icm20948Model m(still_motion());
  configure(m, 3, 3);
  start_magnetometer(m);
  const std::uint64_t before = m.counters().samples;
  const std::int64_t t_reset = m.now_ns() + kS / 2;
  m.schedule_spontaneous_reset(t_reset);
  m.advance_to(m.now_ns() + 1 * kS);
  EXPECT_NEAR(double(m.counters().samples - before), 562.5, 1.0) << "samples stop at the reset";
  EXPECT_EQ(m.counters().spontaneous_resets, 1u);
  EXPECT_EQ(m.counters().resets, 1u);
  EXPECT_EQ(read1(m, Bank0::PWR_MGMT_1), 0x41);
  EXPECT_EQ(read1(m, Bank0::USER_CTRL), 0x00);
  EXPECT_EQ(m.bank(), icm::Bank::USER_BANK_0);
  select(m, 2);
  EXPECT_EQ(read1(m, Bank2::ACCEL_CONFIG), 0x01);
  select(m, 0);
  EXPECT_EQ(m.ak09916().mode(), ak::Mode::POWER_DOWN) << "same supply: the magnetometer resets too";
}

TEST(Icm20948ModelFaults, UnresponsiveAfterReset) {
  Icm20948ModelOptions o;
  o.reset_unresponsive_ns = 11 * kMs;
  Icm20948Model m(still_motion(), o);
  write(m, Bank0::PWR_MGMT_1, 0x80);
  const std::uint8_t who[1] = {0x00};
  EXPECT_EQ(m.on_write(who).error, i2c::I2cError::no_ack);
  m.advance_to(11 * kMs);
  EXPECT_EQ(read1(m, Bank0::WHO_AM_I), 0xEA);
}

TEST(Icm20948ModelFaults, MagnetometerAbsent) {
  Icm20948Model m(still_motion());
  m.set_magnetometer_absent(true);
  configure(m, 0, 0);
  write(m, Bank0::USER_CTRL, 0x20);
  select(m, 3);
  write(m, Bank3::I2C_SLV4_ADDR, 0x8C);
  write(m, Bank3::I2C_SLV4_REG, 0x01);
  write(m, Bank3::I2C_SLV4_CTRL, 0x80);
  write(m, Bank3::I2C_SLV0_ADDR, 0x8C);
  write(m, Bank3::I2C_SLV0_REG, 0x10);
  write(m, Bank3::I2C_SLV0_CTRL, 0x89);
  select(m, 0);
  m.advance_to(m.now_ns() + 2 * kBaseTick_ns);
  EXPECT_EQ(read1(m, Bank0::I2C_MST_STATUS), 0x40 | 0x10 | 0x01) << "SLV4_DONE | SLV4_NACK | SLV0_NACK";
  EXPECT_EQ(read(m, icm::value(Bank0::EXT_SLV_SENS_DATA_00), 9), std::vector<std::uint8_t>(9, 0));
  EXPECT_GE(m.counters().slave_nacks, 3u);
  // In bypass the host sees no acknowledge either.
  write(m, Bank0::USER_CTRL, 0x00);
  write(m, Bank0::INT_PIN_CFG, 0x02);
  const std::uint8_t wia[1] = {0x00};
  EXPECT_EQ(m.ak09916().on_write(wia).error, i2c::I2cError::no_ack);
}

TEST(Icm20948ModelFaults, MagnetometerOverflow) {
  Icm20948Model m(still_motion());
  m.set_magnetometer_overflow(true);
  start_magnetometer(m);
  m.advance_to(m.now_ns() + 20 * kMs);
  const auto ext = read(m, icm::value(Bank0::EXT_SLV_SENS_DATA_00), 9);
  EXPECT_EQ(ext[8] & 0x08, 0x08) << "HOFL in ST2";
}

// A recording played back: state k holds on [k/rate, (k+1)/rate) and the recording
// repeats; an empty one is at rest.
TEST(Motion, LoopedRecordingHoldsEachStateAndRepeats) {
  std::vector<MotionState> states(4);
  for (int k = 0; k < 4; ++k) states[k].temp_c = 10.0 * k;
  const MotionTrajectory m = looped_motion(states, 2.0);  // 2 Hz: 2 s long
  EXPECT_EQ(m(0.0).temp_c, 0.0);
  EXPECT_EQ(m(0.49).temp_c, 0.0);
  EXPECT_EQ(m(0.5).temp_c, 10.0);
  EXPECT_EQ(m(1.99).temp_c, 30.0);
  EXPECT_EQ(m(2.0).temp_c, 0.0);
  EXPECT_EQ(m(7.6).temp_c, 30.0);   // 7.6 s = 3 loops + 1.6 s: state 3
  EXPECT_EQ(m(-0.1).temp_c, 30.0);  // before 0: the end of the previous loop
  EXPECT_NEAR(looped_motion({}, 2.0)(1.0).specific_force_mps2.z(), kG, 1e-12);
}

TEST(Motion, TumbleIsARigidRotation) {
  const auto tumble = slow_tumble(0.5);
  const MotionState s0 = tumble(0.0);
  EXPECT_NEAR(s0.specific_force_mps2.z(), kG, 1e-12) << "starts flat, z up";
  for (double t = 0.0; t < 20.0; t += 0.7) {
    const MotionState s = tumble(t);
    EXPECT_NEAR(s.specific_force_mps2.norm(), kG, 1e-9);
    EXPECT_NEAR(s.field_uT.norm(), 50.0, 1e-6);
    EXPECT_NEAR(s.angular_rate_rps.norm(), 0.5, 1e-12);
    // A world-fixed vector seen from the body turns as dv/dt = -w x v.
    const double dt = 1e-6;
    const Eigen::Vector3d dv = (tumble(t + dt).specific_force_mps2 - tumble(t - dt).specific_force_mps2) / (2 * dt);
    EXPECT_LT((dv + s.angular_rate_rps.cross(s.specific_force_mps2)).norm(), 1e-5);
  }
}

TEST(Icm20948Model, SixtySecondsAt1125HzIsCheap) {
  Icm20948Model m(slow_tumble());
  std::uint64_t edges = 0;
  m.set_data_ready_callback([&](std::int64_t) { ++edges; });
  start_magnetometer(m);
  write(m, Bank0::INT_ENABLE_1, 0x01);
  write(m, Bank0::FIFO_EN_2, 0x1E);
  write(m, Bank0::USER_CTRL, 0x60);
  const std::uint64_t s0 = m.counters().samples;
  const std::int64_t t0 = m.now_ns();
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::int64_t t = 1; t <= 60'000; ++t) {
    m.advance_to(t0 + t * kMs);
    if (t % 10 == 0) {
      write(m, Bank0::FIFO_RST, 0x1F);
      write(m, Bank0::FIFO_RST, 0x00);
    }
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf("model: %llu samples (60 s at 1125 Hz) in %.3f s wall, %.2f us per sample\n",
              static_cast<unsigned long long>(m.counters().samples - s0), wall_s,
              1e6 * wall_s / double(m.counters().samples - s0));
  EXPECT_NEAR(double(m.counters().samples - s0), 67500.0, 1.0);
  EXPECT_EQ(m.counters().fifo_overflows, 0u);
#if !defined(__SANITIZE_ADDRESS__)
  EXPECT_LT(wall_s, 0.5);
#endif
}

}  // namespace
}  // namespace physiod::drivers::imu
