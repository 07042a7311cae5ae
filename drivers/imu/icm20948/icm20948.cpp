// The ICM-20948 driver (see icm20948.h). Register facts: icm20948_registers.h and
// ak09916_registers.h (ICM-20948 datasheet DS-000189 rev 1.3: register map and user
// bank register descriptions; AK09916 datasheet section 9). Conversions: accelerometer
// LSB/g and gyroscope LSB/dps from the datasheet's sensitivity tables (g = standard
// gravity 9.80665 m/s^2), temperature (TEMP_OUT - 0) / 333.87 + 21 degC (TEMP_OUT's
// description), magnetometer 0.15 uT/LSB (AK09916 table 5) with its y and z axes turned
// onto the ICM's (ICM-20948 datasheet, "orientation of axes of sensitivity").
#include "drivers/imu/icm20948/icm20948.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

#include "model/common/units.h"

namespace physiod::drivers::imu {

namespace reg = icm20948;
namespace ak = ak09916;
using reg::Bank;
using reg::Bank0;
using reg::Bank2;
using reg::Bank3;
using reg::bits;
using reg::value;

namespace {

// The data record, in register order from ACCEL_XOUT_H: the direct burst and a FIFO
// frame share it (the FIFO writes its sources in register order: datasheet FIFO_EN_1/2).
constexpr int kAccelOffset = 0;
constexpr int kGyroOffset = value(Bank0::GYRO_XOUT_H) - value(Bank0::ACCEL_XOUT_H);
constexpr int kTempOffset = value(Bank0::TEMP_OUT_H) - value(Bank0::ACCEL_XOUT_H);
constexpr int kExtOffset = value(Bank0::EXT_SLV_SENS_DATA_00) - value(Bank0::ACCEL_XOUT_H);
constexpr std::size_t kSensorBytes = kExtOffset;  // 14: accel, gyro, temperature
// Slave 0 reads the AK09916 from ST1 through ST2 (9 bytes): reading ST2 ends the
// AK09916's data protection, so a measurement that completed meanwhile is released.
constexpr std::size_t kMagBytes = ak::value(ak::Register::ST2) - ak::value(ak::Register::ST1) + 1;
constexpr int kSt1Offset = kExtOffset;
constexpr int kHxOffset = kExtOffset + ak::value(ak::Register::HXL) - ak::value(ak::Register::ST1);
constexpr int kSt2Offset = kExtOffset + ak::value(ak::Register::ST2) - ak::value(ak::Register::ST1);
static_assert(kSensorBytes + kMagBytes == 23, "ACCEL_XOUT_H..EXT_SLV_SENS_DATA_08 is 0x2D..0x43");
static_assert(kMagBytes <= value(reg::I2cSlvCtrl::I2C_SLV_LENG_MASK), "slave 0 reads at most 15 bytes");

// FIFO_EN_2 for the record above (accelerometer, the three gyro axes, temperature).
constexpr std::uint8_t kFifoEn2Sensors = bits(reg::FifoEn2::ACCEL_FIFO_EN, reg::FifoEn2::GYRO_X_FIFO_EN,
                                             reg::FifoEn2::GYRO_Y_FIFO_EN, reg::FifoEn2::GYRO_Z_FIFO_EN,
                                             reg::FifoEn2::TEMP_FIFO_EN);
static_assert(reg::fifo_sensor_bytes(kFifoEn2Sensors) == static_cast<int>(kSensorBytes));

// The datasheet's 3 dB bandwidths per DLPFCFG (GYRO_CONFIG_1 and ACCEL_CONFIG tables), Hz.
constexpr double kGyroDlpfBandwidth_hz[8] = {196.6, 151.8, 119.5, 51.2, 23.9, 11.6, 5.7, 361.4};
constexpr double kAccelDlpfBandwidth_hz[8] = {246.0, 246.0, 111.4, 50.4, 23.9, 11.5, 5.7, 473.0};
constexpr std::uint8_t kDlpfcfgMax = 7;

// Waits and limits of the state machine (ours, not the datasheet's).
constexpr std::int64_t kResetPollInterval_ns = 10'000'000;     // re-read PWR_MGMT_1 while the reset runs
constexpr std::int64_t kResetGiveUp_ns = 1'000'000'000;        // a reset not done by then is retried
constexpr std::int64_t kSlave4MinTimeout_ns = 50'000'000;      // slave 4 runs on the sample clock
constexpr std::int64_t kStallMin_ns = 200'000'000;             // no samples this long: reconfigure
constexpr int kStallPeriods = 20;
constexpr int kMaxConfigureAttempts = 3;
constexpr std::int64_t kConfigureRetry_ns = 10'000'000;

std::string hex(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", v & 0xFFu);
  return buf;
}

std::string ms_text(std::int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f ms", static_cast<double>(ns) / 1e6);
  return buf;
}

std::int16_t be16(const std::uint8_t* p) { return static_cast<std::int16_t>((p[0] << 8) | p[1]); }
std::int16_t le16(const std::uint8_t* p) { return static_cast<std::int16_t>((p[1] << 8) | p[0]); }

// An AK09916 count on the ICM's axis i (kAxisSignInIcmFrame). Its output range is
// -32752..32752 (AK09916 table 5), so the sign turn is exact for every measurement;
// -32768, which it never outputs, is clamped rather than overflowing.
std::int16_t mag_count_on_icm_axis(std::int16_t ak_count, std::size_t i) {
  const int turned = ak::kAxisSignInIcmFrame[i] * static_cast<int>(ak_count);
  return static_cast<std::int16_t>(std::clamp<int>(turned, std::numeric_limits<std::int16_t>::min(),
                                                   std::numeric_limits<std::int16_t>::max()));
}

// The scale of the samples at these full scales: accelerometer g/LSB in standard gravity,
// gyroscope dps/LSB in rad/s (DS-000189 section 3.1/3.2 sensitivity tables), temperature
// (TEMP_OUT - RoomTemp_Offset) / Temp_Sensitivity + 21 degC (TEMP_OUT's description),
// magnetometer 0.15 uT/LSB (AK09916 table 5).
ImuScale sample_scale(reg::AccelFs accel_fs, reg::GyroFs gyro_fs) {
  ImuScale sc;
  sc.accel_fs_code = value(accel_fs);
  sc.gyro_fs_code = value(gyro_fs);
  sc.accel_mps2_per_count = kStandardGravity_mps2 / reg::accel_sensitivity_lsb_per_g(accel_fs);
  sc.gyro_rps_per_count = kRadPerDeg / reg::gyro_sensitivity_lsb_per_dps(gyro_fs);
  sc.mag_uT_per_count = ak::kScale_uT_per_lsb;
  sc.temp_c_per_count = 1.0 / reg::kTempSensitivityLsbPerDegC;
  sc.temp_offset_c = reg::kTempReference_c - reg::kTempRoomOffsetLsb / reg::kTempSensitivityLsbPerDegC;
  return sc;
}

std::uint8_t rate_divider(double rate_hz) {
  const double div = std::round(reg::kBaseOdr_hz / rate_hz - 1.0);
  return static_cast<std::uint8_t>(std::clamp(div, 0.0, 255.0));
}

// The fastest continuous mode not faster than the ODR (so slave 0, reading once per
// sample, sees every measurement: no data overrun), 10 Hz at the slowest.
ak::Mode mag_mode_for(double odr_hz) {
  for (const ak::Mode m : {ak::Mode::CONTINUOUS_100HZ, ak::Mode::CONTINUOUS_50HZ, ak::Mode::CONTINUOUS_20HZ})
    if (odr_hz * static_cast<double>(ak::continuous_period_ns(m)) >= 1e9) return m;
  return ak::Mode::CONTINUOUS_10HZ;
}

std::uint8_t dlpfcfg_for(const double (&bandwidth_hz)[8], double odr_hz) {
  std::uint8_t best = 6;  // the narrowest: 5.7 Hz
  for (std::uint8_t c = 0; c <= kDlpfcfgMax; ++c)
    if (bandwidth_hz[c] <= odr_hz / 4.0 && bandwidth_hz[c] > bandwidth_hz[best]) best = c;
  return best;
}

}  // namespace

std::uint8_t gyro_dlpfcfg_for(double odr_hz) { return dlpfcfg_for(kGyroDlpfBandwidth_hz, odr_hz); }
std::uint8_t accel_dlpfcfg_for(double odr_hz) { return dlpfcfg_for(kAccelDlpfBandwidth_hz, odr_hz); }

std::string check_config(const Icm20948Config& c) {
  const double min_rate_hz = reg::kBaseOdr_hz / 256.0;
  if (!(c.rate_hz >= min_rate_hz * 0.999 && c.rate_hz <= reg::kBaseOdr_hz * 1.001)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "rate %g Hz is outside %.2f..%g Hz (1125 / (1 + div))", c.rate_hz, min_rate_hz,
                  reg::kBaseOdr_hz);
    return buf;
  }
  if (!i2c::is_device_address(c.address)) return "address " + hex(c.address) + " is not a 7-bit device address";
  if (c.gyro_dlpfcfg && *c.gyro_dlpfcfg > kDlpfcfgMax) return "gyro DLPFCFG must be 0..7";
  if (c.accel_dlpfcfg && *c.accel_dlpfcfg > kDlpfcfgMax) return "accel DLPFCFG must be 0..7";
  if (c.read_mode == Icm20948ReadMode::direct && !c.edges_are_samples)
    return "direct reads need the INT pin's edges (a timer's ticks are not samples): use the FIFO";
  if (!(c.fifo_read_hz > 0)) return "fifo_read_hz must be positive";
  if (c.fifo_size_bytes < static_cast<int>(2 * (kSensorBytes + kMagBytes)) || c.fifo_size_bytes > reg::kFifoCountMax)
    return "fifo_size_bytes must hold at least two frames and fit FIFO_CNT";
  if (c.max_consecutive_errors < 1) return "max_consecutive_errors must be at least 1";
  if (c.first_backoff_ns <= 0 || c.max_backoff_ns < c.first_backoff_ns) return "bad backoff times";
  if (c.check_interval_ns < 0 || c.checks_per_call < 1) return "bad configuration check cadence";
  return {};
}

std::string_view to_string(Icm20948::State s) {
  switch (s) {
    case Icm20948::State::not_started: return "not_started";
    case Icm20948::State::waiting_reset: return "waiting_reset";
    case Icm20948::State::configuring: return "configuring";
    case Icm20948::State::streaming: return "streaming";
    case Icm20948::State::backoff: return "backoff";
    case Icm20948::State::failed: return "failed";
  }
  return "unknown";
}

Icm20948::Icm20948(i2c::I2cBus& bus, Icm20948Config config)
    : bus_(bus), config_(std::move(config)), config_error_(check_config(config_)) {
  if (!config_error_.empty()) return;
  rate_div_ = rate_divider(config_.rate_hz);
  odr_hz_ = reg::gyro_odr_hz(rate_div_);
  exact_period_ns_ = 1e9 / odr_hz_;
  period_ns_ = std::llround(exact_period_ns_);
  fifo_mode_ = config_.read_mode == Icm20948ReadMode::fifo ||
               (config_.read_mode == Icm20948ReadMode::automatic &&
                (odr_hz_ > config_.fifo_above_hz || !config_.edges_are_samples));
  mag_mode_ = mag_mode_for(odr_hz_);
  scale_ = sample_scale(config_.accel_fs, config_.gyro_fs);
  build_program();
}

std::string Icm20948::where() const { return hex(config_.address) + " on " + std::string(bus_.name()); }

DeviceState Icm20948::device_state() const {
  switch (state_) {
    case State::not_started: return DeviceState::not_started;
    case State::waiting_reset:
    case State::configuring: return streamed_once_ ? DeviceState::reconnecting : DeviceState::connecting;
    case State::streaming: return DeviceState::streaming;
    case State::backoff: return DeviceState::reconnecting;
    case State::failed: return DeviceState::failed;
  }
  return DeviceState::failed;
}

double Icm20948::read_rate_hz() const {
  return fifo_mode_ ? odr_hz_ / static_cast<double>(frames_per_read_) : odr_hz_;
}

std::int64_t Icm20948::next_poll_ns() const {
  switch (state_) {
    case State::not_started: return std::numeric_limits<std::int64_t>::min();
    case State::waiting_reset:
    case State::configuring:
    case State::backoff: return due_ns_;
    case State::streaming: {
      const std::int64_t stall_ns = std::max<std::int64_t>(kStallMin_ns, kStallPeriods * period_ns_);
      return std::min(next_check_ns_, last_data_ns_ + stall_ns);
    }
    case State::failed: return std::numeric_limits<std::int64_t>::max();
  }
  return std::numeric_limits<std::int64_t>::max();
}

// ---- Bus access ------------------------------------------------------------------------

bool Icm20948::transfer_failed(const i2c::I2cStatus& status, std::string_view what) {
  ++counters_.transfer_errors;
  ++consecutive_errors_;
  bank_.reset();  // a failed select, or a chip that reset: REG_BANK_SEL is not known any more
  last_error_ = std::string(what) + " at " + where() + ": " + std::string(i2c::to_string(status.error)) +
                (status.message.empty() ? "" : " (" + status.message + ")");
  return false;
}

bool Icm20948::select_bank(Bank bank) {
  if (bank_ == bank) return true;
  const std::uint8_t out[2] = {value(Bank0::REG_BANK_SEL), value(bank)};
  ++counters_.transfers;
  const i2c::I2cStatus st = bus_.write(config_.address, out);
  if (!st) return transfer_failed(st, "REG_BANK_SEL write");
  consecutive_errors_ = 0;
  bank_ = bank;
  return true;
}

bool Icm20948::read_regs(Bank bank, std::uint8_t r, std::span<std::uint8_t> into) {
  if (!select_bank(bank)) return false;
  const std::uint8_t out[1] = {r};
  ++counters_.transfers;
  const i2c::I2cStatus st = bus_.write_read(config_.address, out, into);
  if (!st) return transfer_failed(st, "read of " + hex(r));
  consecutive_errors_ = 0;
  return true;
}

bool Icm20948::write_reg(Bank bank, std::uint8_t r, std::uint8_t v) {
  if (!select_bank(bank)) return false;
  const std::uint8_t out[2] = {r, v};
  ++counters_.transfers;
  const i2c::I2cStatus st = bus_.write(config_.address, out);
  if (!st) return transfer_failed(st, "write of " + hex(r));
  consecutive_errors_ = 0;
  return true;
}

// ---- The configuration program ---------------------------------------------------------

void Icm20948::build_program() {
  mag_active_ = config_.magnetometer && !mag_failed_;
  frame_bytes_ = kSensorBytes + (mag_active_ ? kMagBytes : 0);
  const std::size_t frames_in_fifo = static_cast<std::size_t>(config_.fifo_size_bytes) / frame_bytes_;
  // At most half the FIFO per read, so a read that comes a read period late still fits.
  frames_per_read_ = std::clamp<std::uint64_t>(static_cast<std::uint64_t>(odr_hz_ / config_.fifo_read_hz), 1,
                                               std::max<std::size_t>(1, frames_in_fifo / 2));
  settings_.clear();
  program_.clear();
  const auto setting = [this](Bank bank, std::uint8_t r, std::uint8_t v, std::uint8_t mask, std::string_view name) {
    settings_.push_back({bank, r, static_cast<std::uint8_t>(v & mask), mask, name});
    Step s;
    s.kind = Step::Kind::setting;
    s.index = settings_.size() - 1;
    s.what = name;
    program_.push_back(s);
  };
  const auto action = [this](Bank bank, std::uint8_t r, std::uint8_t v, std::string_view what) {
    Step s;
    s.kind = Step::Kind::write;
    s.bank = bank;
    s.reg = r;
    s.value = v;
    s.what = what;
    program_.push_back(s);
  };
  const auto wait = [this](std::int64_t ns, std::string_view what) {
    Step s;
    s.kind = Step::Kind::wait;
    s.wait_ns = ns;
    s.what = what;
    program_.push_back(s);
  };
  const auto slv4 = [this](Step::Kind kind, ak::Register r, std::uint8_t v, std::uint8_t mask, std::string_view what) {
    Step s;
    s.kind = kind;
    s.reg = ak::value(r);
    s.value = v;
    s.mask = mask;
    s.what = what;
    program_.push_back(s);
  };
  const std::uint8_t gyro_dlpf = config_.gyro_dlpfcfg.value_or(gyro_dlpfcfg_for(odr_hz_));
  const std::uint8_t accel_dlpf = config_.accel_dlpfcfg.value_or(accel_dlpfcfg_for(odr_hz_));

  // Wake: out of sleep, clock auto-select (the PLL once it runs), every sensor on; the
  // I2C master clocked by the sample rate, not duty-cycled (LP_CONFIG resets to
  // I2C_MST_CYCLE), so slave 0 reads the magnetometer at each sample.
  setting(Bank::USER_BANK_0, value(Bank0::PWR_MGMT_1), value(reg::PwrMgmt1::CLKSEL_AUTO),
          bits(reg::PwrMgmt1::SLEEP, reg::PwrMgmt1::LP_EN, reg::PwrMgmt1::TEMP_DIS, reg::PwrMgmt1::CLKSEL_MASK),
          "PWR_MGMT_1");
  setting(Bank::USER_BANK_0, value(Bank0::PWR_MGMT_2), 0,
          bits(reg::PwrMgmt2::DISABLE_ACCEL, reg::PwrMgmt2::DISABLE_GYRO), "PWR_MGMT_2");
  setting(Bank::USER_BANK_0, value(Bank0::LP_CONFIG), 0,
          bits(reg::LpConfig::I2C_MST_CYCLE, reg::LpConfig::ACCEL_CYCLE, reg::LpConfig::GYRO_CYCLE), "LP_CONFIG");
  // FIFO and I2C master off while the rest is set up (a reconfigure may find them on).
  action(Bank::USER_BANK_0, value(Bank0::USER_CTRL), 0, "USER_CTRL (FIFO and I2C master off)");

  // Rate, full scale, DLPF (FCHOICE = 1: the dividers only apply with the DLPF on). The
  // accelerometer's 12-bit divider gets the gyro's value: both at the same ODR, aligned.
  setting(Bank::USER_BANK_2, value(Bank2::GYRO_SMPLRT_DIV), rate_div_, 0xFF, "GYRO_SMPLRT_DIV");
  setting(Bank::USER_BANK_2, value(Bank2::GYRO_CONFIG_1), reg::gyro_config_1(config_.gyro_fs, gyro_dlpf, true),
          bits(reg::GyroConfig1::GYRO_DLPFCFG_MASK, reg::GyroConfig1::GYRO_FS_SEL_MASK, reg::GyroConfig1::GYRO_FCHOICE),
          "GYRO_CONFIG_1");
  setting(Bank::USER_BANK_2, value(Bank2::ACCEL_SMPLRT_DIV_1), reg::accel_smplrt_div_1(rate_div_),
          reg::kAccelSmplrtDiv1Mask, "ACCEL_SMPLRT_DIV_1");
  setting(Bank::USER_BANK_2, value(Bank2::ACCEL_SMPLRT_DIV_2), reg::accel_smplrt_div_2(rate_div_), 0xFF,
          "ACCEL_SMPLRT_DIV_2");
  setting(Bank::USER_BANK_2, value(Bank2::ACCEL_CONFIG), reg::accel_config(config_.accel_fs, accel_dlpf, true),
          bits(reg::AccelConfig::ACCEL_DLPFCFG_MASK, reg::AccelConfig::ACCEL_FS_SEL_MASK,
               reg::AccelConfig::ACCEL_FCHOICE),
          "ACCEL_CONFIG");
  setting(Bank::USER_BANK_2, value(Bank2::ODR_ALIGN_EN), value(reg::OdrAlignEn::ODR_ALIGN_EN),
          value(reg::OdrAlignEn::ODR_ALIGN_EN), "ODR_ALIGN_EN");

  // INT1: active high, push-pull, a 50 us pulse per sample (see icm20948.h), no bypass.
  setting(Bank::USER_BANK_0, value(Bank0::INT_PIN_CFG), 0,
          bits(reg::IntPinCfg::INT1_ACTL, reg::IntPinCfg::INT1_OPEN, reg::IntPinCfg::INT1_LATCH__EN,
               reg::IntPinCfg::INT_ANYRD_2CLEAR, reg::IntPinCfg::ACTL_FSYNC, reg::IntPinCfg::FSYNC_INT_MODE_EN,
               reg::IntPinCfg::BYPASS_EN),
          "INT_PIN_CFG");
  setting(Bank::USER_BANK_0, value(Bank0::INT_ENABLE_1), value(reg::IntEnable1::RAW_DATA_0_RDY_EN),
          value(reg::IntEnable1::RAW_DATA_0_RDY_EN), "INT_ENABLE_1");

  if (mag_active_) {
    // The auxiliary master at the datasheet's recommended ~345.6 kHz, a STOP between
    // slave reads; external sensor data shadowed only once every slave has been read,
    // so a sample's ST1..ST2 bytes come from one transaction.
    setting(Bank::USER_BANK_3, value(Bank3::I2C_MST_CTRL),
            bits(reg::I2cMstCtrl::I2C_MST_P_NSR, reg::I2cMstCtrl::I2C_MST_CLK_400_KHZ),
            bits(reg::I2cMstCtrl::MULT_MST_EN, reg::I2cMstCtrl::I2C_MST_P_NSR, reg::I2cMstCtrl::I2C_MST_CLK_MASK),
            "I2C_MST_CTRL");
    setting(Bank::USER_BANK_3, value(Bank3::I2C_MST_DELAY_CTRL), value(reg::I2cMstDelayCtrl::DELAY_ES_SHADOW),
            bits(reg::I2cMstDelayCtrl::DELAY_ES_SHADOW, reg::I2cMstDelayCtrl::I2C_SLV4_DELAY_EN,
                 reg::I2cMstDelayCtrl::I2C_SLV3_DELAY_EN, reg::I2cMstDelayCtrl::I2C_SLV2_DELAY_EN,
                 reg::I2cMstDelayCtrl::I2C_SLV1_DELAY_EN, reg::I2cMstDelayCtrl::I2C_SLV0_DELAY_EN),
            "I2C_MST_DELAY_CTRL");
    action(Bank::USER_BANK_3, value(Bank3::I2C_SLV0_CTRL), 0, "I2C_SLV0_CTRL (off while slave 4 works)");
    action(Bank::USER_BANK_0, value(Bank0::USER_CTRL),
           bits(reg::UserCtrl::I2C_MST_EN, reg::UserCtrl::I2C_MST_RST), "USER_CTRL (I2C master reset and on)");
    wait(reg::kI2cMasterResetWait_ns, "I2C master reset");
    // The AK09916 through slave 4: soft reset, identity, continuous mode.
    slv4(Step::Kind::slv4_write, ak::Register::CNTL3, ak::value(ak::Cntl3::SRST), 0xFF, "AK09916 CNTL3 (SRST)");
    wait(ak::kResetWait_ns, "AK09916 reset");
    slv4(Step::Kind::slv4_read, ak::Register::WIA1, ak::kCompanyId, 0xFF, "AK09916 WIA1");
    slv4(Step::Kind::slv4_read, ak::Register::WIA2, ak::kDeviceId, 0xFF, "AK09916 WIA2");
    slv4(Step::Kind::slv4_write, ak::Register::CNTL2, ak::value(mag_mode_), 0xFF, "AK09916 CNTL2 (mode)");
    wait(ak::kModeTransitionWait_ns, "AK09916 mode change");
    slv4(Step::Kind::slv4_read, ak::Register::CNTL2, ak::value(mag_mode_), ak::kModeMask, "AK09916 CNTL2");
    // Slave 0: ST1..ST2 at every sample into EXT_SLV_SENS_DATA_00..08.
    setting(Bank::USER_BANK_3, value(Bank3::I2C_SLV0_ADDR), value(reg::I2cSlvAddr::I2C_SLV_RNW) | ak::kI2cAddress,
            0xFF, "I2C_SLV0_ADDR");
    setting(Bank::USER_BANK_3, value(Bank3::I2C_SLV0_REG), ak::value(ak::Register::ST1), 0xFF, "I2C_SLV0_REG");
    setting(Bank::USER_BANK_3, value(Bank3::I2C_SLV0_CTRL),
            value(reg::I2cSlvCtrl::I2C_SLV_EN) | static_cast<std::uint8_t>(kMagBytes), 0xFF, "I2C_SLV0_CTRL");
  }

  // The FIFO: the same record per sample; snapshot mode (a full FIFO drops new bytes and
  // keeps its frames aligned, where stream mode would overwrite the oldest bytes and
  // misalign every frame); FIFO_CFG = 1 as several sources write it.
  setting(Bank::USER_BANK_0, value(Bank0::FIFO_EN_1),
          fifo_mode_ && mag_active_ ? value(reg::FifoEn1::SLV_0_FIFO_EN) : 0,
          bits(reg::FifoEn1::SLV_0_FIFO_EN, reg::FifoEn1::SLV_1_FIFO_EN, reg::FifoEn1::SLV_2_FIFO_EN,
               reg::FifoEn1::SLV_3_FIFO_EN),
          "FIFO_EN_1");
  setting(Bank::USER_BANK_0, value(Bank0::FIFO_EN_2), fifo_mode_ ? kFifoEn2Sensors : 0,
          bits(reg::FifoEn2::ACCEL_FIFO_EN, reg::FifoEn2::GYRO_X_FIFO_EN, reg::FifoEn2::GYRO_Y_FIFO_EN,
               reg::FifoEn2::GYRO_Z_FIFO_EN, reg::FifoEn2::TEMP_FIFO_EN),
          "FIFO_EN_2");
  setting(Bank::USER_BANK_0, value(Bank0::FIFO_MODE), value(reg::FifoMode::SNAPSHOT), value(reg::FifoMode::SNAPSHOT),
          "FIFO_MODE");
  setting(Bank::USER_BANK_0, value(Bank0::FIFO_CFG), fifo_mode_ ? value(reg::FifoCfg::FIFO_CFG) : 0,
          value(reg::FifoCfg::FIFO_CFG), "FIFO_CFG");
  setting(Bank::USER_BANK_0, value(Bank0::USER_CTRL),
          static_cast<std::uint8_t>((mag_active_ ? value(reg::UserCtrl::I2C_MST_EN) : 0) |
                                    (fifo_mode_ ? value(reg::UserCtrl::FIFO_EN) : 0)),
          bits(reg::UserCtrl::DMP_EN, reg::UserCtrl::FIFO_EN, reg::UserCtrl::I2C_MST_EN, reg::UserCtrl::I2C_IF_DIS),
          "USER_CTRL");

  // Let the gyro start (35 ms from sleep) and the magnetometer make a first measurement
  // that slave 0 copies, so the first sample carries real data.
  const std::int64_t mag_wait_ns = mag_active_ ? ak::continuous_period_ns(mag_mode_) + 2 * period_ns_ : 0;
  wait(std::max(reg::kGyroStartup_ns, mag_wait_ns), "sensor start-up");
  Step verify;
  verify.kind = Step::Kind::verify;
  verify.what = "read-back";
  program_.push_back(verify);
}

// ---- The state machine -----------------------------------------------------------------

void Icm20948::poll(std::int64_t now_ns) {
  switch (state_) {
    case State::not_started:
      if (!config_error_.empty()) {
        fail("bad configuration: " + config_error_);
        return;
      }
      start(now_ns);
      break;
    case State::waiting_reset: wait_reset(now_ns); break;
    case State::configuring: configure(now_ns); break;
    case State::streaming: {
      const std::int64_t stall_ns = std::max<std::int64_t>(kStallMin_ns, kStallPeriods * period_ns_);
      if (now_ns - last_data_ns_ > stall_ns) {
        const std::string why = "no samples for " + ms_text(now_ns - last_data_ns_);
        if (samples_since_configure_) {
          reconfigure(now_ns, why);
        } else {
          lose(now_ns, why + " after configuring");
        }
        return;
      }
      check_configuration(now_ns);
      break;
    }
    case State::backoff:
      if (now_ns >= due_ns_) start(now_ns);
      break;
    case State::failed: return;
  }
  if (consecutive_errors_ >= config_.max_consecutive_errors && state_ != State::failed && state_ != State::backoff)
    lose(now_ns, std::to_string(consecutive_errors_) + " transfer errors in a row, last: " + last_error_);
}

// Probe (read-only unless the register bank must be put back to 0), then DEVICE_RESET.
void Icm20948::start(std::int64_t now_ns) {
  bank_.reset();
  consecutive_errors_ = 0;
  const auto refuse = [&](std::string why) {
    if (config_.fail_on_first_probe && !streamed_once_) {
      fail(std::move(why));
      return;
    }
    backoff_ns_ = backoff_ns_ > 0 ? std::min(2 * backoff_ns_, config_.max_backoff_ns) : config_.first_backoff_ns;
    state_ = State::backoff;
    due_ns_ = now_ns + backoff_ns_;
    message_ = why + "; retrying in " + ms_text(backoff_ns_);
  };
  const auto bus_message = [&](const i2c::I2cStatus& st, std::string_view what) {
    if (st.error == i2c::I2cError::no_ack) return "no device at " + where();
    return "I2C " + std::string(i2c::to_string(st.error)) + " " + std::string(what) + " at " + where() +
           (st.message.empty() ? "" : ": " + st.message);
  };
  // One register of the bank the chip is in (the bank is not known yet, so not read_regs).
  const auto probe_read = [&](Bank0 r, std::string_view what, std::uint8_t& into) {
    const std::uint8_t out[1] = {value(r)};
    ++counters_.transfers;
    const i2c::I2cStatus st = bus_.write_read(config_.address, out, std::span<std::uint8_t>(&into, 1));
    if (st) return true;
    ++counters_.transfer_errors;
    refuse(bus_message(st, what));
    return false;
  };
  std::uint8_t bank_sel = 0;
  if (!probe_read(Bank0::REG_BANK_SEL, "reading REG_BANK_SEL", bank_sel)) return;
  if ((bank_sel & reg::kBankSelMask) != value(Bank::USER_BANK_0)) {
    if (!select_bank(Bank::USER_BANK_0)) {
      refuse(last_error_);
      return;
    }
  } else {
    bank_ = Bank::USER_BANK_0;
  }
  std::uint8_t who = 0;
  if (!probe_read(Bank0::WHO_AM_I, "reading WHO_AM_I", who)) return;
  if (who != reg::kWhoAmI) {
    refuse("WHO_AM_I " + hex(who) + " at " + where() + ": not an ICM-20948 (want " + hex(reg::kWhoAmI) + ")");
    return;
  }
  if (!write_reg(Bank::USER_BANK_0, value(Bank0::PWR_MGMT_1), value(reg::PwrMgmt1::DEVICE_RESET))) {
    refuse(last_error_);
    return;
  }
  bank_.reset();  // the reset puts REG_BANK_SEL back to 0, but nothing proves it did
  reset_at_ns_ = now_ns;
  due_ns_ = now_ns + reg::kResetWait_ns;
  state_ = State::waiting_reset;
  message_ = "resetting " + where();
}

void Icm20948::wait_reset(std::int64_t now_ns) {
  if (now_ns < due_ns_) return;
  std::uint8_t who = 0;
  std::uint8_t pwr = 0;
  if (!read_regs(Bank::USER_BANK_0, value(Bank0::WHO_AM_I), std::span<std::uint8_t>(&who, 1)) ||
      !read_regs(Bank::USER_BANK_0, value(Bank0::PWR_MGMT_1), std::span<std::uint8_t>(&pwr, 1))) {
    due_ns_ = now_ns + kResetPollInterval_ns;  // still starting up; poll() gives up after a burst
    return;
  }
  if (who != reg::kWhoAmI) {
    lose(now_ns, "WHO_AM_I " + hex(who) + " at " + where() + " after reset (want " + hex(reg::kWhoAmI) + ")");
    return;
  }
  if (pwr != reg::kResetPwrMgmt1) {
    if (now_ns - reset_at_ns_ > kResetGiveUp_ns) {
      lose(now_ns, "reset of " + where() + " did not complete: PWR_MGMT_1 reads " + hex(pwr));
      return;
    }
    due_ns_ = now_ns + kResetPollInterval_ns;
    return;
  }
  state_ = State::configuring;
  message_ = "configuring " + where();
  build_program();
  step_ = 0;
  step_started_ = false;
  configure_attempts_ = 0;
  due_ns_ = now_ns;
  configure(now_ns);
}

void Icm20948::configure(std::int64_t now_ns) {
  while (state_ == State::configuring && step_ < program_.size()) {
    if (now_ns < due_ns_) return;
    const StepResult r = run_step(program_[step_], now_ns);
    if (r == StepResult::wait) return;
    if (r == StepResult::failed) {
      if (consecutive_errors_ > 0) {
        // A transfer failed: repeat the step (poll() gives up after a burst).
        step_started_ = false;
        due_ns_ = now_ns + kConfigureRetry_ns;
        return;
      }
      ++configure_attempts_;
      const bool mag_step = program_[step_].kind == Step::Kind::slv4_read ||
                            program_[step_].kind == Step::Kind::slv4_write;
      if (configure_attempts_ >= kMaxConfigureAttempts) {
        if (mag_step) {
          // The chip works but its magnetometer does not: deliver accel and gyro.
          mag_failed_ = true;
          build_program();
          message_ += "; streaming without the magnetometer";
          configure_attempts_ = 0;
        } else {
          lose(now_ns, message_);
          return;
        }
      }
      step_ = 0;
      step_started_ = false;
      due_ns_ = now_ns + kConfigureRetry_ns;
      return;
    }
    ++step_;
    step_started_ = false;
  }
  if (state_ == State::configuring) start_streaming(now_ns);
}

Icm20948::StepResult Icm20948::run_step(const Step& s, std::int64_t now_ns) {
  switch (s.kind) {
    case Step::Kind::setting: {
      const Icm20948Setting& e = settings_[s.index];
      return write_reg(e.bank, e.reg, e.value) ? StepResult::done : StepResult::failed;
    }
    case Step::Kind::write: return write_reg(s.bank, s.reg, s.value) ? StepResult::done : StepResult::failed;
    case Step::Kind::wait:
      if (!step_started_) {
        step_started_ = true;
        due_ns_ = now_ns + s.wait_ns;
        return StepResult::wait;
      }
      return StepResult::done;
    case Step::Kind::slv4_write:
    case Step::Kind::slv4_read: {
      const bool is_read = s.kind == Step::Kind::slv4_read;
      if (!step_started_) {
        const std::uint8_t addr = is_read ? (value(reg::I2cSlvAddr::I2C_SLV_RNW) | ak::kI2cAddress) : ak::kI2cAddress;
        // DO before CTRL: setting I2C_SLV4_EN starts the transfer.
        if (!write_reg(Bank::USER_BANK_3, value(Bank3::I2C_SLV4_ADDR), addr) ||
            !write_reg(Bank::USER_BANK_3, value(Bank3::I2C_SLV4_REG), s.reg) ||
            (!is_read && !write_reg(Bank::USER_BANK_3, value(Bank3::I2C_SLV4_DO), s.value)) ||
            !write_reg(Bank::USER_BANK_3, value(Bank3::I2C_SLV4_CTRL), value(reg::I2cSlv4Ctrl::I2C_SLV4_EN)))
          return StepResult::failed;
        step_started_ = true;
        step_deadline_ns_ = now_ns + slave4_timeout_ns();
        due_ns_ = now_ns + std::llround(1e9 / reg::kBaseOdr_hz);
        return StepResult::wait;
      }
      std::uint8_t status = 0;
      if (!read_regs(Bank::USER_BANK_0, value(Bank0::I2C_MST_STATUS), std::span<std::uint8_t>(&status, 1)))
        return StepResult::failed;
      if (reg::has(status, reg::I2cMstStatus::I2C_SLV4_NACK)) {
        message_ = std::string(s.what) + ": the AK09916 did not acknowledge (slave 4)";
        return StepResult::failed;
      }
      if (!reg::has(status, reg::I2cMstStatus::I2C_SLV4_DONE)) {
        if (now_ns >= step_deadline_ns_) {
          message_ = std::string(s.what) + ": slave 4 transfer not done in " + ms_text(slave4_timeout_ns());
          return StepResult::failed;
        }
        due_ns_ = now_ns + std::llround(1e9 / reg::kBaseOdr_hz);
        return StepResult::wait;
      }
      if (!is_read) return StepResult::done;
      std::uint8_t di = 0;
      if (!read_regs(Bank::USER_BANK_3, value(Bank3::I2C_SLV4_DI), std::span<std::uint8_t>(&di, 1)))
        return StepResult::failed;
      if ((di & s.mask) != (s.value & s.mask)) {
        message_ = std::string(s.what) + " reads " + hex(di) + " (want " + hex(s.value) + ")";
        return StepResult::failed;
      }
      return StepResult::done;
    }
    case Step::Kind::verify:
      for (const Icm20948Setting& e : settings_) {
        std::uint8_t v = 0;
        if (!read_regs(e.bank, e.reg, std::span<std::uint8_t>(&v, 1))) return StepResult::failed;
        if ((v & e.mask) != e.value) {
          message_ = std::string(e.name) + " reads " + hex(v) + " after configuring, wrote " + hex(e.value) +
                     " (mask " + hex(e.mask) + ")";
          return StepResult::failed;
        }
      }
      return StepResult::done;
  }
  return StepResult::failed;
}

std::int64_t Icm20948::slave4_timeout_ns() const {
  return std::max<std::int64_t>(kSlave4MinTimeout_ns, 3 * period_ns_);
}

bool Icm20948::reset_fifo() {
  return write_reg(Bank::USER_BANK_0, value(Bank0::FIFO_RST), value(reg::FifoRst::FIFO_RESET)) &&
         write_reg(Bank::USER_BANK_0, value(Bank0::FIFO_RST), 0);
}

void Icm20948::restart_fifo(std::int64_t now_ns) {
  reset_fifo();
  stream_start_ns_ = now_ns;  // edges before now belong to the frames thrown away
  pending_frames_ = 0;
  last_edge_ns_.reset();
  sequence_resync_ = true;    // the sequence continues from the time gap
}

void Icm20948::start_streaming(std::int64_t now_ns) {
  if (fifo_mode_ && !reset_fifo()) {
    due_ns_ = now_ns + kConfigureRetry_ns;
    return;  // still configuring: the next poll() tries again (or gives up after a burst)
  }
  if (!select_bank(Bank::USER_BANK_0)) return;
  state_ = State::streaming;
  if (last_sample_ns_) sequence_resync_ = true;
  streamed_once_ = true;
  backoff_ns_ = 0;
  stream_start_ns_ = now_ns;
  last_data_ns_ = now_ns;
  last_read_ns_ = now_ns;
  samples_since_configure_ = false;
  next_check_ns_ = now_ns + config_.check_interval_ns;
  check_cursor_ = 0;
  last_edge_ns_.reset();
  pending_frames_ = 0;
  reported_missed_credit_ = 0;
  char buf[160];
  std::snprintf(buf, sizeof buf, "streaming at %.1f Hz (%s, %s) from %s%s", odr_hz_, fifo_mode_ ? "FIFO" : "direct",
                config_.edges_are_samples ? "data-ready" : "timer", where().c_str(),
                config_.magnetometer && !mag_active_ ? ", magnetometer not answering" : "");
  message_ = buf;
}

void Icm20948::check_configuration(std::int64_t now_ns) {
  if (now_ns < next_check_ns_) return;
  next_check_ns_ = now_ns + config_.check_interval_ns;
  const std::size_t cycle = settings_.size() + 1;  // the settings, then WHO_AM_I
  for (int i = 0; i < config_.checks_per_call; ++i) {
    const std::size_t k = check_cursor_++ % cycle;
    std::uint8_t v = 0;
    if (k == settings_.size()) {
      if (!read_regs(Bank::USER_BANK_0, value(Bank0::WHO_AM_I), std::span<std::uint8_t>(&v, 1))) return;
      if (v != reg::kWhoAmI) {
        lose(now_ns, "WHO_AM_I at " + where() + " changed to " + hex(v));
        return;
      }
      continue;
    }
    const Icm20948Setting& e = settings_[k];
    if (!read_regs(e.bank, e.reg, std::span<std::uint8_t>(&v, 1))) return;
    if ((v & e.mask) != e.value) {
      reconfigure(now_ns, std::string(e.name) + " reads " + hex(v) + ", configured " + hex(e.value));
      return;
    }
  }
  select_bank(Bank::USER_BANK_0);  // the data path reads bank 0: leave it selected
}

void Icm20948::reconfigure(std::int64_t now_ns, std::string why) {
  ++counters_.reconfigurations;
  message_ = std::move(why) + ": reconfiguring";
  state_ = State::configuring;
  bank_.reset();
  build_program();
  step_ = 0;
  step_started_ = false;
  configure_attempts_ = 0;
  due_ns_ = now_ns;
}

void Icm20948::lose(std::int64_t now_ns, std::string why) {
  ++counters_.resets;
  backoff_ns_ = backoff_ns_ > 0 ? std::min(2 * backoff_ns_, config_.max_backoff_ns) : config_.first_backoff_ns;
  state_ = State::backoff;
  due_ns_ = now_ns + backoff_ns_;
  bank_.reset();
  consecutive_errors_ = 0;
  message_ = std::move(why) + "; resetting in " + ms_text(backoff_ns_);
}

void Icm20948::fail(std::string why) {
  state_ = State::failed;
  message_ = std::move(why);
}

// ---- Samples ---------------------------------------------------------------------------

std::vector<ImuSample> Icm20948::on_data_ready(const gpio::EdgeRead& read, std::int64_t now_ns) {
  std::vector<ImuSample> out;
  on_data_ready(read.edges, read.missed, now_ns, out);
  return out;
}

std::size_t Icm20948::on_data_ready(std::span<const gpio::Edge> edges, std::uint64_t line_missed,
                                    std::int64_t now_ns, std::vector<ImuSample>& out) {
  if (state_ != State::streaming) return 0;
  // Edges from before the stream began belong to samples the configuration (or the FIFO
  // reset) discarded.
  while (!edges.empty() && edges.front().timestamp_ns <= stream_start_ns_) edges = edges.subspan(1);
  const std::size_t n = fifo_mode_ ? read_fifo(edges, line_missed, now_ns, out) : read_direct(edges, line_missed, out);
  if (n > 0) {
    last_data_ns_ = now_ns;
    samples_since_configure_ = true;
  }
  if (consecutive_errors_ >= config_.max_consecutive_errors)
    lose(now_ns, std::to_string(consecutive_errors_) + " transfer errors in a row, last: " + last_error_);
  return n;
}

// Edges missing between consecutive data-ready edges (a gap beyond 1.5 periods). The
// line's own count of lost edges is counted at once; a gap it already explains is not
// counted again.
std::uint64_t Icm20948::count_gaps(std::span<const gpio::Edge> edges, std::uint64_t line_missed) {
  counters_.missed_edges += line_missed;
  reported_missed_credit_ += line_missed;
  std::uint64_t gaps = 0;
  for (const gpio::Edge& e : edges) {
    if (last_edge_ns_) {
      const std::int64_t dt = e.timestamp_ns - *last_edge_ns_;
      if (2 * dt > 3 * period_ns_)
        gaps += static_cast<std::uint64_t>(std::llround(static_cast<double>(dt) / exact_period_ns_)) - 1;
    }
    last_edge_ns_ = e.timestamp_ns;
  }
  const std::uint64_t explained = std::min(gaps, reported_missed_credit_);
  reported_missed_credit_ -= explained;
  counters_.missed_edges += gaps - explained;
  return gaps;
}

std::uint64_t Icm20948::next_sequence(std::int64_t t_ns) {
  std::uint64_t seq = next_sequence_;
  if (sequence_resync_ && last_sample_ns_) {
    // After a restart or a FIFO reset the chip's sample count is lost: continue from the
    // time gap since the last sample delivered.
    const double periods = static_cast<double>(t_ns - *last_sample_ns_) / exact_period_ns_;
    seq = last_sequence_ + static_cast<std::uint64_t>(std::max<long long>(1, std::llround(periods)));
  }
  sequence_resync_ = false;
  next_sequence_ = seq + 1;
  last_sequence_ = seq;
  last_sample_ns_ = t_ns;
  return seq;
}

std::size_t Icm20948::read_direct(std::span<const gpio::Edge> edges, std::uint64_t line_missed,
                                  std::vector<ImuSample>& out) {
  if (edges.empty()) {
    counters_.missed_edges += line_missed;
    return 0;
  }
  const std::uint64_t gaps = count_gaps(edges, line_missed);
  // Only the newest sample is in the registers: the ones before it are gone.
  const std::uint64_t lost = (edges.size() - 1) + gaps;
  counters_.skipped_samples += lost;
  next_sequence_ += lost;
  std::uint8_t frame[kSensorBytes + kMagBytes];
  if (!read_regs(Bank::USER_BANK_0, value(Bank0::ACCEL_XOUT_H), std::span<std::uint8_t>(frame, frame_bytes_))) {
    ++next_sequence_;  // this one is lost too
    return 0;
  }
  out.push_back(decode(frame, edges.back().timestamp_ns));
  return 1;
}

std::size_t Icm20948::read_fifo(std::span<const gpio::Edge> edges, std::uint64_t line_missed, std::int64_t now_ns,
                                std::vector<ImuSample>& out) {
  const std::int64_t read_interval_ns = static_cast<std::int64_t>(frames_per_read_) * period_ns_;
  std::int64_t newest_ns = 0;
  if (config_.edges_are_samples) {
    // Every edge is a frame in the FIFO, a lost edge's too: count them all as pending.
    const std::uint64_t gaps = count_gaps(edges, line_missed);
    pending_frames_ += edges.size() + gaps;
    if (!edges.empty()) pending_newest_ns_ = edges.back().timestamp_ns;
    if (pending_frames_ == 0) return 0;
    if (pending_frames_ < frames_per_read_ && now_ns - last_read_ns_ < read_interval_ns) return 0;
    newest_ns = pending_newest_ns_;
  } else {
    counters_.missed_edges += line_missed;
    if (edges.empty() && now_ns - last_read_ns_ < read_interval_ns) return 0;
    // A tick says nothing about when the newest frame was made: within the last period,
    // so take the middle of it (an error of at most half a period).
    newest_ns = (edges.empty() ? now_ns : edges.back().timestamp_ns) - period_ns_ / 2;
  }
  last_read_ns_ = now_ns;

  std::uint8_t count_bytes[2] = {0, 0};
  if (!read_regs(Bank::USER_BANK_0, value(Bank0::FIFO_COUNTH), count_bytes)) return 0;  // frames stay: next call
  const std::size_t count = (static_cast<std::size_t>(count_bytes[0] & reg::kFifoCountHMask) << 8) | count_bytes[1];
  if (count + frame_bytes_ > static_cast<std::size_t>(config_.fifo_size_bytes)) {
    // Full: the chip dropped (or is about to drop) samples. Start clean; the sequence
    // continues from the time gap.
    ++counters_.fifo_overflows;
    restart_fifo(now_ns);
    return 0;
  }
  const std::size_t available = count / frame_bytes_;
  std::size_t k = available;
  if (config_.edges_are_samples) {
    // The oldest frames are the pending edges' (the rest is announced by later edges).
    if (available < pending_frames_) sequence_resync_ = true;  // edges without frames: lost data
    k = std::min<std::size_t>(available, pending_frames_);
    pending_frames_ = 0;
  }
  if (k == 0) return 0;
  buffer_.resize(k * frame_bytes_);
  if (!read_regs(Bank::USER_BANK_0, value(Bank0::FIFO_R_W), buffer_)) {
    // A burst that failed part-way may have popped bytes: the frames are misaligned.
    restart_fifo(now_ns);
    return 0;
  }
  for (std::size_t i = 0; i < k; ++i) {
    std::int64_t t = newest_ns - std::llround(static_cast<double>(k - 1 - i) * exact_period_ns_);
    if (last_sample_ns_ && t <= *last_sample_ns_) t = *last_sample_ns_ + 1;  // timer estimates: stay monotonic
    out.push_back(decode(buffer_.data() + i * frame_bytes_, t));
  }
  return k;
}

ImuSample Icm20948::decode(const std::uint8_t* f, std::int64_t t_ns) {
  ImuSample s;
  s.t_ns = t_ns;
  s.sequence = next_sequence(t_ns);
  s.scale = scale_;
  for (std::size_t i = 0; i < 3; ++i) {
    s.counts.accel[i] = be16(f + kAccelOffset + 2 * i);
    s.counts.gyro[i] = be16(f + kGyroOffset + 2 * i);
  }
  s.counts.temp = be16(f + kTempOffset);
  if (mag_active_) {
    const std::uint8_t st1 = f[kSt1Offset];
    const std::uint8_t st2 = f[kSt2Offset];
    for (std::size_t i = 0; i < 3; ++i) s.counts.mag[i] = mag_count_on_icm_axis(le16(f + kHxOffset + 2 * i), i);
    s.mag_fresh = (st1 & ak::value(ak::St1::DRDY)) != 0;
    s.mag_overflow = (st2 & ak::value(ak::St2::HOFL)) != 0;
    if (s.mag_fresh) ++counters_.mag_samples;
    if (s.mag_fresh && s.mag_overflow) ++counters_.mag_overflows;
    if ((st1 & ak::value(ak::St1::DOR)) != 0) ++counters_.mag_overruns;
  }
  set_si_from_counts(s);
  ++counters_.samples;
  return s;
}

}  // namespace physiod::drivers::imu
