// The ICM-20948's configuration as data (icm20948_config.h): the checks of a
// configuration, the rate divider, DLPF and magnetometer-mode tables, and the program of
// register writes, waits and read-backs a configuration becomes. Register facts:
// icm20948_registers.h (ICM-20948 datasheet DS-000189 rev 1.3, user bank 0-3 register
// descriptions) and ak09916_registers.h (AK09916 datasheet section 9).
#include "drivers/imu/icm20948/icm20948_config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drivers/i2c/i2c_bus.h"
#include "drivers/imu/icm20948/icm20948_samples.h"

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

// FIFO_EN_2 for the frame's sensor part (icm20948_samples.h: accelerometer, the three gyro axes, temperature).
constexpr std::uint8_t kFifoEn2Sensors = bits(reg::FifoEn2::ACCEL_FIFO_EN, reg::FifoEn2::GYRO_X_FIFO_EN,
                                             reg::FifoEn2::GYRO_Y_FIFO_EN, reg::FifoEn2::GYRO_Z_FIFO_EN,
                                             reg::FifoEn2::TEMP_FIFO_EN);
static_assert(reg::fifo_sensor_bytes(kFifoEn2Sensors) == static_cast<int>(kFrameSensorBytes));

// The datasheet's 3 dB bandwidths per DLPFCFG (GYRO_CONFIG_1 and ACCEL_CONFIG tables), Hz.
constexpr double kGyroDlpfBandwidth_hz[8] = {196.6, 151.8, 119.5, 51.2, 23.9, 11.6, 5.7, 361.4};
constexpr double kAccelDlpfBandwidth_hz[8] = {246.0, 246.0, 111.4, 50.4, 23.9, 11.5, 5.7, 473.0};
constexpr std::uint8_t kDlpfcfgMax = 7;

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

std::uint8_t rate_divider(double rate_hz) {
  const double div = std::round(reg::kBaseOdr_hz / rate_hz - 1.0);
  return static_cast<std::uint8_t>(std::clamp(div, 0.0, 255.0));
}

}  // namespace

std::string hex_byte(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", v & 0xFFu);
  return buf;
}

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
  if (!i2c::is_device_address(c.address)) return "address " + hex_byte(c.address) + " is not a 7-bit device address";
  if (c.gyro_dlpfcfg && *c.gyro_dlpfcfg > kDlpfcfgMax) return "gyro DLPFCFG must be 0..7";
  if (c.accel_dlpfcfg && *c.accel_dlpfcfg > kDlpfcfgMax) return "accel DLPFCFG must be 0..7";
  if (c.read_mode == Icm20948ReadMode::direct && !c.edges_are_samples)
    return "direct reads need the INT pin's edges (a timer's ticks are not samples): use the FIFO";
  if (!(c.fifo_read_hz > 0)) return "fifo_read_hz must be positive";
  if (c.fifo_size_bytes < static_cast<int>(2 * (kFrameSensorBytes + kFrameMagBytes)) || c.fifo_size_bytes > reg::kFifoCountMax)
    return "fifo_size_bytes must hold at least two frames and fit FIFO_CNT";
  if (c.max_consecutive_errors < 1) return "max_consecutive_errors must be at least 1";
  if (c.first_backoff_ns <= 0 || c.max_backoff_ns < c.first_backoff_ns) return "bad backoff times";
  if (c.check_interval_ns < 0 || c.checks_per_call < 1) return "bad configuration check cadence";
  if (c.stall_ns <= 0) return "stall_ns must be positive";
  return {};
}

Icm20948Rates icm20948_rates(const Icm20948Config& c) {
  Icm20948Rates r;
  r.rate_div = rate_divider(c.rate_hz);
  r.odr_hz = reg::gyro_odr_hz(r.rate_div);
  r.exact_period_ns = 1e9 / r.odr_hz;
  r.period_ns = std::llround(r.exact_period_ns);
  r.fifo_mode = c.read_mode == Icm20948ReadMode::fifo ||
                (c.read_mode == Icm20948ReadMode::automatic && (r.odr_hz > c.fifo_above_hz || !c.edges_are_samples));
  r.mag_mode = mag_mode_for(r.odr_hz);
  return r;
}

Icm20948Program configuration_program(const Icm20948Config& config, const Icm20948Rates& r, bool mag_active) {
  Icm20948Program p;
  p.frame_bytes = kFrameSensorBytes + (mag_active ? kFrameMagBytes : 0);
  const std::size_t frames_in_fifo = static_cast<std::size_t>(config.fifo_size_bytes) / p.frame_bytes;
  // At most half the FIFO per read, so a read that comes a read period late still fits.
  p.frames_per_read = std::clamp<std::uint64_t>(static_cast<std::uint64_t>(r.odr_hz / config.fifo_read_hz), 1,
                                               std::max<std::size_t>(1, frames_in_fifo / 2));
  p.settings.clear();
  p.steps.clear();
  const auto setting = [&p](Bank bank, std::uint8_t r, std::uint8_t v, std::uint8_t mask, std::string_view name) {
    p.settings.push_back({bank, r, static_cast<std::uint8_t>(v & mask), mask, name});
    Icm20948Step s;
    s.kind = Icm20948Step::Kind::setting;
    s.index = p.settings.size() - 1;
    s.what = name;
    p.steps.push_back(s);
  };
  const auto action = [&p](Bank bank, std::uint8_t r, std::uint8_t v, std::string_view what) {
    Icm20948Step s;
    s.kind = Icm20948Step::Kind::write;
    s.bank = bank;
    s.reg = r;
    s.value = v;
    s.what = what;
    p.steps.push_back(s);
  };
  const auto wait = [&p](std::int64_t ns, std::string_view what) {
    Icm20948Step s;
    s.kind = Icm20948Step::Kind::wait;
    s.wait_ns = ns;
    s.what = what;
    p.steps.push_back(s);
  };
  const auto slv4 = [&p](Icm20948Step::Kind kind, ak::Register r, std::uint8_t v, std::uint8_t mask, std::string_view what) {
    Icm20948Step s;
    s.kind = kind;
    s.reg = ak::value(r);
    s.value = v;
    s.mask = mask;
    s.what = what;
    p.steps.push_back(s);
  };
  const std::uint8_t gyro_dlpf = config.gyro_dlpfcfg.value_or(gyro_dlpfcfg_for(r.odr_hz));
  const std::uint8_t accel_dlpf = config.accel_dlpfcfg.value_or(accel_dlpfcfg_for(r.odr_hz));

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
  setting(Bank::USER_BANK_2, value(Bank2::GYRO_SMPLRT_DIV), r.rate_div, 0xFF, "GYRO_SMPLRT_DIV");
  setting(Bank::USER_BANK_2, value(Bank2::GYRO_CONFIG_1), reg::gyro_config_1(config.gyro_fs, gyro_dlpf, true),
          bits(reg::GyroConfig1::GYRO_DLPFCFG_MASK, reg::GyroConfig1::GYRO_FS_SEL_MASK, reg::GyroConfig1::GYRO_FCHOICE),
          "GYRO_CONFIG_1");
  setting(Bank::USER_BANK_2, value(Bank2::ACCEL_SMPLRT_DIV_1), reg::accel_smplrt_div_1(r.rate_div),
          reg::kAccelSmplrtDiv1Mask, "ACCEL_SMPLRT_DIV_1");
  setting(Bank::USER_BANK_2, value(Bank2::ACCEL_SMPLRT_DIV_2), reg::accel_smplrt_div_2(r.rate_div), 0xFF,
          "ACCEL_SMPLRT_DIV_2");
  setting(Bank::USER_BANK_2, value(Bank2::ACCEL_CONFIG), reg::accel_config(config.accel_fs, accel_dlpf, true),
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

  if (mag_active) {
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
    slv4(Icm20948Step::Kind::slv4_write, ak::Register::CNTL3, ak::value(ak::Cntl3::SRST), 0xFF, "AK09916 CNTL3 (SRST)");
    wait(ak::kResetWait_ns, "AK09916 reset");
    slv4(Icm20948Step::Kind::slv4_read, ak::Register::WIA1, ak::kCompanyId, 0xFF, "AK09916 WIA1");
    slv4(Icm20948Step::Kind::slv4_read, ak::Register::WIA2, ak::kDeviceId, 0xFF, "AK09916 WIA2");
    slv4(Icm20948Step::Kind::slv4_write, ak::Register::CNTL2, ak::value(r.mag_mode), 0xFF, "AK09916 CNTL2 (mode)");
    wait(ak::kModeTransitionWait_ns, "AK09916 mode change");
    slv4(Icm20948Step::Kind::slv4_read, ak::Register::CNTL2, ak::value(r.mag_mode), ak::kModeMask, "AK09916 CNTL2");
    // Slave 0: ST1..ST2 at every sample into EXT_SLV_SENS_DATA_00..08.
    setting(Bank::USER_BANK_3, value(Bank3::I2C_SLV0_ADDR), value(reg::I2cSlvAddr::I2C_SLV_RNW) | ak::kI2cAddress,
            0xFF, "I2C_SLV0_ADDR");
    setting(Bank::USER_BANK_3, value(Bank3::I2C_SLV0_REG), ak::value(ak::Register::ST1), 0xFF, "I2C_SLV0_REG");
    setting(Bank::USER_BANK_3, value(Bank3::I2C_SLV0_CTRL),
            value(reg::I2cSlvCtrl::I2C_SLV_EN) | static_cast<std::uint8_t>(kFrameMagBytes), 0xFF, "I2C_SLV0_CTRL");
  }

  // The FIFO: the same record per sample; snapshot mode (a full FIFO drops new bytes and
  // keeps its frames aligned, where stream mode would overwrite the oldest bytes and
  // misalign every frame); FIFO_CFG = 1 as several sources write it.
  setting(Bank::USER_BANK_0, value(Bank0::FIFO_EN_1),
          r.fifo_mode && mag_active ? value(reg::FifoEn1::SLV_0_FIFO_EN) : 0,
          bits(reg::FifoEn1::SLV_0_FIFO_EN, reg::FifoEn1::SLV_1_FIFO_EN, reg::FifoEn1::SLV_2_FIFO_EN,
               reg::FifoEn1::SLV_3_FIFO_EN),
          "FIFO_EN_1");
  setting(Bank::USER_BANK_0, value(Bank0::FIFO_EN_2), r.fifo_mode ? kFifoEn2Sensors : 0,
          bits(reg::FifoEn2::ACCEL_FIFO_EN, reg::FifoEn2::GYRO_X_FIFO_EN, reg::FifoEn2::GYRO_Y_FIFO_EN,
               reg::FifoEn2::GYRO_Z_FIFO_EN, reg::FifoEn2::TEMP_FIFO_EN),
          "FIFO_EN_2");
  setting(Bank::USER_BANK_0, value(Bank0::FIFO_MODE), value(reg::FifoMode::SNAPSHOT), value(reg::FifoMode::SNAPSHOT),
          "FIFO_MODE");
  setting(Bank::USER_BANK_0, value(Bank0::FIFO_CFG), r.fifo_mode ? value(reg::FifoCfg::FIFO_CFG) : 0,
          value(reg::FifoCfg::FIFO_CFG), "FIFO_CFG");
  setting(Bank::USER_BANK_0, value(Bank0::USER_CTRL),
          static_cast<std::uint8_t>((mag_active ? value(reg::UserCtrl::I2C_MST_EN) : 0) |
                                    (r.fifo_mode ? value(reg::UserCtrl::FIFO_EN) : 0)),
          bits(reg::UserCtrl::DMP_EN, reg::UserCtrl::FIFO_EN, reg::UserCtrl::I2C_MST_EN, reg::UserCtrl::I2C_IF_DIS),
          "USER_CTRL");

  // Let the gyro start (35 ms from sleep) and the magnetometer make a first measurement
  // that slave 0 copies, so the first sample carries real data.
  const std::int64_t mag_wait_ns = mag_active ? ak::continuous_period_ns(r.mag_mode) + 2 * r.period_ns : 0;
  wait(std::max(reg::kGyroStartup_ns, mag_wait_ns), "sensor start-up");
  Icm20948Step verify;
  verify.kind = Icm20948Step::Kind::verify;
  verify.what = "read-back";
  p.steps.push_back(verify);
  return p;
}

}  // namespace physiod::drivers::imu
