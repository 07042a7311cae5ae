// ICM-20948 register map: user banks, register addresses, bit fields, reset values,
// sensitivities, rates and timings, as the datasheet gives them (TDK InvenSense
// DS-000189 rev 1.3: the register map tables and the per-bank register descriptions;
// the gyroscope and accelerometer specification tables for sensitivities and start-up
// times; the temperature sensor table and TEMP_OUT's description).
// Cross-checked against datasheet-derived register headers (PX4 InvenSense_ICM20948,
// SparkFun ICM_20948_REGISTERS.h); where they differ from each other it says so below.
// The driver (icm20948.h) and the device model (icm20948_model.h) both use it: no magic
// numbers outside this file.
#pragma once

#include <cstdint>
#include <type_traits>

#include "model/common/units.h"

namespace physiod::drivers::imu::icm20948 {

// REG_BANK_SEL (0x7F in every bank) holds the user bank in USER_BANK[5:4]; the enum's
// values are the register values to write (datasheet, REG_BANK_SEL in each bank's description).
enum class Bank : std::uint8_t {
  USER_BANK_0 = 0x00,
  USER_BANK_1 = 0x10,
  USER_BANK_2 = 0x20,
  USER_BANK_3 = 0x30,
};
inline constexpr std::uint8_t kBankSelMask = 0x30;  // USER_BANK[5:4]; other bits reserved
inline constexpr int kBankSelShift = 4;
inline constexpr int kBankCount = 4;

// ---- Bank 0 (datasheet: user bank 0 register map) ----
enum class Bank0 : std::uint8_t {
  WHO_AM_I = 0x00,
  USER_CTRL = 0x03,
  LP_CONFIG = 0x05,
  PWR_MGMT_1 = 0x06,
  PWR_MGMT_2 = 0x07,
  INT_PIN_CFG = 0x0F,
  INT_ENABLE = 0x10,
  INT_ENABLE_1 = 0x11,
  INT_ENABLE_2 = 0x12,
  INT_ENABLE_3 = 0x13,
  I2C_MST_STATUS = 0x17,
  INT_STATUS = 0x19,
  INT_STATUS_1 = 0x1A,
  INT_STATUS_2 = 0x1B,
  INT_STATUS_3 = 0x1C,
  DELAY_TIMEH = 0x28,
  DELAY_TIMEL = 0x29,
  ACCEL_XOUT_H = 0x2D,
  ACCEL_XOUT_L = 0x2E,
  ACCEL_YOUT_H = 0x2F,
  ACCEL_YOUT_L = 0x30,
  ACCEL_ZOUT_H = 0x31,
  ACCEL_ZOUT_L = 0x32,
  GYRO_XOUT_H = 0x33,
  GYRO_XOUT_L = 0x34,
  GYRO_YOUT_H = 0x35,
  GYRO_YOUT_L = 0x36,
  GYRO_ZOUT_H = 0x37,
  GYRO_ZOUT_L = 0x38,
  TEMP_OUT_H = 0x39,
  TEMP_OUT_L = 0x3A,
  EXT_SLV_SENS_DATA_00 = 0x3B,  // .. EXT_SLV_SENS_DATA_23 = 0x52, 24 bytes
  EXT_SLV_SENS_DATA_23 = 0x52,
  FIFO_EN_1 = 0x66,
  FIFO_EN_2 = 0x67,
  FIFO_RST = 0x68,
  FIFO_MODE = 0x69,
  FIFO_COUNTH = 0x70,
  FIFO_COUNTL = 0x71,
  FIFO_R_W = 0x72,
  // 0x74 in the datasheet's table and in SparkFun's header; one hobby header
  // (KXR-UCF flightsoftware) has 0x73, which is not in the datasheet's map.
  DATA_RDY_STATUS = 0x74,
  FIFO_CFG = 0x76,
  REG_BANK_SEL = 0x7F,
};
inline constexpr int kExtSlvSensDataCount = 24;  // EXT_SLV_SENS_DATA_00..23

// ---- Bank 1: self-test and accelerometer offsets (datasheet: user bank 1 register map) ----
enum class Bank1 : std::uint8_t {
  SELF_TEST_X_GYRO = 0x02,
  SELF_TEST_Y_GYRO = 0x03,
  SELF_TEST_Z_GYRO = 0x04,
  SELF_TEST_X_ACCEL = 0x0E,
  SELF_TEST_Y_ACCEL = 0x0F,
  SELF_TEST_Z_ACCEL = 0x10,
  XA_OFFS_H = 0x14,
  XA_OFFS_L = 0x15,
  YA_OFFS_H = 0x17,
  YA_OFFS_L = 0x18,
  ZA_OFFS_H = 0x1A,
  ZA_OFFS_L = 0x1B,
  TIMEBASE_CORRECTION_PLL = 0x28,
  REG_BANK_SEL = 0x7F,
};

// ---- Bank 2: gyro and accel configuration (datasheet: user bank 2 register map) ----
enum class Bank2 : std::uint8_t {
  GYRO_SMPLRT_DIV = 0x00,
  GYRO_CONFIG_1 = 0x01,
  GYRO_CONFIG_2 = 0x02,
  XG_OFFS_USRH = 0x03,
  XG_OFFS_USRL = 0x04,
  YG_OFFS_USRH = 0x05,
  YG_OFFS_USRL = 0x06,
  ZG_OFFS_USRH = 0x07,
  ZG_OFFS_USRL = 0x08,
  ODR_ALIGN_EN = 0x09,
  ACCEL_SMPLRT_DIV_1 = 0x10,  // ACCEL_SMPLRT_DIV[11:8] in bits 3:0
  ACCEL_SMPLRT_DIV_2 = 0x11,  // ACCEL_SMPLRT_DIV[7:0]
  ACCEL_INTEL_CTRL = 0x12,
  ACCEL_WOM_THR = 0x13,
  ACCEL_CONFIG = 0x14,
  ACCEL_CONFIG_2 = 0x15,
  FSYNC_CONFIG = 0x52,
  TEMP_CONFIG = 0x53,
  MOD_CTRL_USR = 0x54,
  REG_BANK_SEL = 0x7F,
};

// ---- Bank 3: the auxiliary I2C master (datasheet: user bank 3 register map) ----
enum class Bank3 : std::uint8_t {
  I2C_MST_ODR_CONFIG = 0x00,
  I2C_MST_CTRL = 0x01,
  I2C_MST_DELAY_CTRL = 0x02,
  I2C_SLV0_ADDR = 0x03,
  I2C_SLV0_REG = 0x04,
  I2C_SLV0_CTRL = 0x05,
  I2C_SLV0_DO = 0x06,
  I2C_SLV1_ADDR = 0x07,
  I2C_SLV1_REG = 0x08,
  I2C_SLV1_CTRL = 0x09,
  I2C_SLV1_DO = 0x0A,
  I2C_SLV2_ADDR = 0x0B,
  I2C_SLV2_REG = 0x0C,
  I2C_SLV2_CTRL = 0x0D,
  I2C_SLV2_DO = 0x0E,
  I2C_SLV3_ADDR = 0x0F,
  I2C_SLV3_REG = 0x10,
  I2C_SLV3_CTRL = 0x11,
  I2C_SLV3_DO = 0x12,
  I2C_SLV4_ADDR = 0x13,
  I2C_SLV4_REG = 0x14,
  I2C_SLV4_CTRL = 0x15,
  I2C_SLV4_DO = 0x16,
  I2C_SLV4_DI = 0x17,
  REG_BANK_SEL = 0x7F,
};

// ---- Bit fields. Each enum's values are masks within its register. ----

// USER_CTRL (bank 0, 0x03; reset 0x00).
enum class UserCtrl : std::uint8_t {
  DMP_EN = 0x80,
  FIFO_EN = 0x40,
  I2C_MST_EN = 0x20,   // the auxiliary I2C master drives the AUX_CL/AUX_DA pins
  I2C_IF_DIS = 0x10,   // SPI only: never set it on an I2C host
  DMP_RST = 0x08,      // self-clearing
  SRAM_RST = 0x04,     // self-clearing
  I2C_MST_RST = 0x02,  // self-clearing
};

// LP_CONFIG (bank 0, 0x05; reset 0x40).
enum class LpConfig : std::uint8_t {
  I2C_MST_CYCLE = 0x40,  // the I2C master runs at I2C_MST_ODR_CONFIG's rate (duty-cycled)
  ACCEL_CYCLE = 0x20,
  GYRO_CYCLE = 0x10,
};

// PWR_MGMT_1 (bank 0, 0x06; reset 0x41: asleep, clock auto-select).
enum class PwrMgmt1 : std::uint8_t {
  DEVICE_RESET = 0x80,  // resets every register to its default, then self-clears
  SLEEP = 0x40,
  LP_EN = 0x20,
  TEMP_DIS = 0x08,
  CLKSEL_MASK = 0x07,
  CLKSEL_INTERNAL_20MHZ = 0x00,
  CLKSEL_AUTO = 0x01,  // PLL when ready, else the internal oscillator (1..5 all select this)
  CLKSEL_STOP = 0x07,  // stops the clock, keeps timing in reset
};

// PWR_MGMT_2 (bank 0, 0x07; reset 0x00: all on). The datasheet defines 111 (off) and
// 000 (on) for each 3-bit field.
enum class PwrMgmt2 : std::uint8_t {
  DISABLE_ACCEL = 0x38,
  DISABLE_GYRO = 0x07,
};

// INT_PIN_CFG (bank 0, 0x0F; reset 0x00).
enum class IntPinCfg : std::uint8_t {
  INT1_ACTL = 0x80,         // 1: INT1 active low
  INT1_OPEN = 0x40,         // 1: open drain
  INT1_LATCH__EN = 0x20,    // 1: held until cleared; 0: a 50 us pulse
  INT_ANYRD_2CLEAR = 0x10,  // 1: any read clears the status; 0: reading INT_STATUS* clears it
  ACTL_FSYNC = 0x08,
  FSYNC_INT_MODE_EN = 0x04,
  BYPASS_EN = 0x02,  // with I2C_MST_EN = 0: AUX bus joined to the host bus (AK09916 at 0x0C)
};

// INT_ENABLE (bank 0, 0x10).
enum class IntEnable : std::uint8_t {
  REG_WOF_EN = 0x80,
  WOM_INT_EN = 0x08,
  PLL_RDY_EN = 0x04,
  DMP_INT1_EN = 0x02,
  I2C_MST_INT_EN = 0x01,
};

// INT_ENABLE_1 (bank 0, 0x11).
enum class IntEnable1 : std::uint8_t {
  RAW_DATA_0_RDY_EN = 0x01,  // raw sensor data ready on INT1
};

// INT_ENABLE_2 (bank 0, 0x12) / INT_ENABLE_3 (0x13): one bit per FIFO, 4:0.
enum class IntEnable2 : std::uint8_t {
  FIFO_OVERFLOW_EN = 0x1F,
};
enum class IntEnable3 : std::uint8_t {
  FIFO_WM_EN = 0x1F,
};

// I2C_MST_STATUS (bank 0, 0x17): read clears it.
enum class I2cMstStatus : std::uint8_t {
  PASS_THROUGH = 0x80,
  I2C_SLV4_DONE = 0x40,
  I2C_LOST_ARB = 0x20,
  I2C_SLV4_NACK = 0x10,
  I2C_SLV3_NACK = 0x08,
  I2C_SLV2_NACK = 0x04,
  I2C_SLV1_NACK = 0x02,
  I2C_SLV0_NACK = 0x01,
};

// INT_STATUS (bank 0, 0x19).
enum class IntStatus : std::uint8_t {
  WOM_INT = 0x08,
  PLL_RDY_INT = 0x04,
  DMP_INT1 = 0x02,
  I2C_MST_INT = 0x01,
};

// INT_STATUS_1 (bank 0, 0x1A).
enum class IntStatus1 : std::uint8_t {
  RAW_DATA_0_RDY_INT = 0x01,
};

// INT_STATUS_2 (bank 0, 0x1B) / INT_STATUS_3 (0x1C): one bit per FIFO, 4:0.
enum class IntStatus2 : std::uint8_t {
  FIFO_OVERFLOW_INT = 0x1F,
};
enum class IntStatus3 : std::uint8_t {
  FIFO_WM_INT = 0x1F,
};

// FIFO_EN_1 (bank 0, 0x66): the slaves' EXT_SLV_SENS_DATA bytes into the FIFO.
enum class FifoEn1 : std::uint8_t {
  SLV_3_FIFO_EN = 0x08,
  SLV_2_FIFO_EN = 0x04,
  SLV_1_FIFO_EN = 0x02,
  SLV_0_FIFO_EN = 0x01,
};

// FIFO_EN_2 (bank 0, 0x67).
enum class FifoEn2 : std::uint8_t {
  ACCEL_FIFO_EN = 0x10,
  GYRO_Z_FIFO_EN = 0x08,
  GYRO_Y_FIFO_EN = 0x04,
  GYRO_X_FIFO_EN = 0x02,
  TEMP_FIFO_EN = 0x01,
};

// FIFO_RST (bank 0, 0x68): FIFO_RESET[4:0]; assert (1) then de-assert (0) to empty it.
enum class FifoRst : std::uint8_t {
  FIFO_RESET = 0x1F,
};

// FIFO_MODE (bank 0, 0x69): FIFO_MODE[4:0] = 0: stream (a full FIFO overwrites its
// oldest bytes), 1: snapshot (a full FIFO takes no more).
enum class FifoMode : std::uint8_t {
  STREAM = 0x00,
  SNAPSHOT = 0x1F,  // every FIFO; bit 0 alone is enough for FIFO 0 (PX4 writes Bit0)
};

// FIFO_COUNTH (bank 0, 0x70) holds FIFO_CNT[12:8] in bits 4:0; FIFO_COUNTL FIFO_CNT[7:0].
// Reading FIFO_COUNTH latches FIFO_COUNTL, so read H first (datasheet, FIFO_COUNTH).
inline constexpr std::uint8_t kFifoCountHMask = 0x1F;

// DATA_RDY_STATUS (bank 0, 0x74).
enum class DataRdyStatus : std::uint8_t {
  WOF_STATUS = 0x80,
  RAW_DATA_RDY = 0x0F,
};

// FIFO_CFG (bank 0, 0x76): 1 when more than one sensor writes the FIFO (interrupt at the
// end of a full set).
enum class FifoCfg : std::uint8_t {
  FIFO_CFG = 0x01,
};

// GYRO_CONFIG_1 (bank 2, 0x01; reset 0x01: 250 dps, DLPF on, DLPFCFG 0).
enum class GyroConfig1 : std::uint8_t {
  GYRO_DLPFCFG_MASK = 0x38,  // GYRO_DLPFCFG[2:0] in bits 5:3
  GYRO_FS_SEL_MASK = 0x06,   // GYRO_FS_SEL[1:0] in bits 2:1
  GYRO_FCHOICE = 0x01,       // 0: DLPF bypassed (9 kHz ODR, the divider unused)
};
inline constexpr int kGyroDlpfcfgShift = 3;
inline constexpr int kGyroFsSelShift = 1;

// GYRO_CONFIG_2 (bank 2, 0x02).
enum class GyroConfig2 : std::uint8_t {
  XGYRO_CTEN = 0x20,
  YGYRO_CTEN = 0x10,
  ZGYRO_CTEN = 0x08,
  GYRO_AVGCFG_MASK = 0x07,
};

// ODR_ALIGN_EN (bank 2, 0x09).
enum class OdrAlignEn : std::uint8_t {
  ODR_ALIGN_EN = 0x01,
};

// ACCEL_SMPLRT_DIV_1 (bank 2, 0x10): the top four bits of the 12-bit divider.
inline constexpr std::uint8_t kAccelSmplrtDiv1Mask = 0x0F;
inline constexpr std::uint16_t kAccelSmplrtDivMax = 0x0FFF;

// ACCEL_CONFIG (bank 2, 0x14; reset 0x01: 2 g, DLPF on, DLPFCFG 0).
enum class AccelConfig : std::uint8_t {
  ACCEL_DLPFCFG_MASK = 0x38,  // ACCEL_DLPFCFG[2:0] in bits 5:3
  ACCEL_FS_SEL_MASK = 0x06,   // ACCEL_FS_SEL[1:0] in bits 2:1
  ACCEL_FCHOICE = 0x01,       // 0: DLPF bypassed (4.5 kHz ODR, the divider unused)
};
inline constexpr int kAccelDlpfcfgShift = 3;
inline constexpr int kAccelFsSelShift = 1;

// ACCEL_CONFIG_2 (bank 2, 0x15).
enum class AccelConfig2 : std::uint8_t {
  AX_ST_EN_REG = 0x10,
  AY_ST_EN_REG = 0x08,
  AZ_ST_EN_REG = 0x04,
  DEC3_CFG_MASK = 0x03,
};

// I2C_MST_CTRL (bank 3, 0x01).
enum class I2cMstCtrl : std::uint8_t {
  MULT_MST_EN = 0x80,
  I2C_MST_P_NSR = 0x10,  // 1: stop between slave reads, 0: restart
  I2C_MST_CLK_MASK = 0x0F,
  I2C_MST_CLK_400_KHZ = 0x07,  // the datasheet's recommended 345.6 kHz (its 400 kHz max)
};

// I2C_MST_DELAY_CTRL (bank 3, 0x02).
enum class I2cMstDelayCtrl : std::uint8_t {
  DELAY_ES_SHADOW = 0x80,
  I2C_SLV4_DELAY_EN = 0x10,
  I2C_SLV3_DELAY_EN = 0x08,
  I2C_SLV2_DELAY_EN = 0x04,
  I2C_SLV1_DELAY_EN = 0x02,
  I2C_SLV0_DELAY_EN = 0x01,
};

// I2C_SLVn_ADDR (bank 3; n = 0..4): RNW + the 7-bit address.
enum class I2cSlvAddr : std::uint8_t {
  I2C_SLV_RNW = 0x80,  // 1: a read transfer
  I2C_ID_MASK = 0x7F,
};

// I2C_SLVn_CTRL (bank 3; n = 0..3).
enum class I2cSlvCtrl : std::uint8_t {
  I2C_SLV_EN = 0x80,
  I2C_SLV_BYTE_SW = 0x40,  // swap the bytes of each word
  I2C_SLV_REG_DIS = 0x20,  // no register address written first
  I2C_SLV_GRP = 0x10,      // words start at odd register addresses
  I2C_SLV_LENG_MASK = 0x0F,  // bytes to read, 0..15
};

// I2C_SLV4_CTRL (bank 3, 0x15): one byte per transfer, I2C_SLV4_DONE when finished.
enum class I2cSlv4Ctrl : std::uint8_t {
  I2C_SLV4_EN = 0x80,  // start a transfer; the chip clears it when the transfer is done
  I2C_SLV4_INT_EN = 0x40,
  I2C_SLV4_REG_DIS = 0x20,
  I2C_MST_DLY_MASK = 0x1F,
};

// ---- Values ----

inline constexpr std::uint8_t kWhoAmI = 0xEA;  // WHO_AM_I (datasheet, WHO_AM_I)
// The chip's 7-bit I2C address: 0b110100 + the AD0 pin (datasheet, I2C interface section).
inline constexpr std::uint8_t kI2cAddressAd0Low = 0x68;
inline constexpr std::uint8_t kI2cAddressAd0High = 0x69;  // most breakout boards pull AD0 high

// Reset values that are not 0x00 (datasheet register map, "reset value" column).
// The datasheet gives 0x00 for every other register of banks 0, 2 and 3 (bank 1's
// self-test registers hold factory values).
inline constexpr std::uint8_t kResetLpConfig = 0x40;
inline constexpr std::uint8_t kResetPwrMgmt1 = 0x41;
inline constexpr std::uint8_t kResetGyroConfig1 = 0x01;
inline constexpr std::uint8_t kResetAccelConfig = 0x01;

// Full-scale selections (GYRO_FS_SEL / ACCEL_FS_SEL field values, unshifted).
enum class GyroFs : std::uint8_t { FS_250_DPS = 0, FS_500_DPS = 1, FS_1000_DPS = 2, FS_2000_DPS = 3 };
enum class AccelFs : std::uint8_t { FS_2G = 0, FS_4G = 1, FS_8G = 2, FS_16G = 3 };

// Sensitivity scale factors (datasheet: gyroscope and accelerometer specification tables).
inline constexpr double kGyroSensitivityLsbPerDps[4] = {131.0, 65.5, 32.8, 16.4};
inline constexpr double kGyroFullScale_dps[4] = {250.0, 500.0, 1000.0, 2000.0};
inline constexpr double kAccelSensitivityLsbPerG[4] = {16384.0, 8192.0, 4096.0, 2048.0};
inline constexpr double kAccelFullScale_g[4] = {2.0, 4.0, 8.0, 16.0};
// The "g" of LSB/g is standard gravity (kStandardGravity_mps2, model/common/units.h).

// Temperature (datasheet: TEMP_OUT's description): TEMP_degC =
// (TEMP_OUT - RoomTemp_Offset) / Temp_Sensitivity + 21 degC, RoomTemp_Offset = 0 LSB.
inline constexpr double kTempSensitivityLsbPerDegC = 333.87;
inline constexpr double kTempRoomOffsetLsb = 0.0;
inline constexpr double kTempReference_c = 21.0;

// Sample rates (datasheet: GYRO_SMPLRT_DIV, ACCEL_SMPLRT_DIV_1/2): with the
// DLPF on (FCHOICE = 1) ODR = 1.125 kHz / (1 + div).
inline constexpr double kBaseOdr_hz = 1125.0;

// FIFO size. DS-000189 rev 1.3 says 512 bytes (its feature list: a "512-byte FIFO
// buffer"), and PX4 sizes its buffer 512. FIFO_CNT is 13 bits wide, and bench
// measurements (ICM20948_WE library notes) find 4096 bytes fit when the DMP is unused:
// the FIFO lives in the DMP's SRAM. A driver must read FIFO_COUNT rather than assume
// either; the model defaults to the datasheet's 512.
inline constexpr int kFifoSizeDatasheetBytes = 512;
inline constexpr int kFifoSizeObservedBytes = 4096;
inline constexpr int kFifoCountMax = 0x1FFF;  // 13-bit FIFO_CNT

// Timings. Start-up for register access from power-up: 11 ms typical, 100 ms max
// (datasheet electrical characteristics, "start-up time for register read/write"; as
// recalled, not re-checked against the PDF here); the same wait is the
// safe one after DEVICE_RESET (ArduPilot and the InvenSense eMD code wait 100 ms).
// Gyro start-up from sleep 35 ms, accel 20 ms (datasheet gyroscope / accelerometer tables).
inline constexpr std::int64_t kStartupTypical_ns = 11'000'000;
inline constexpr std::int64_t kResetWait_ns = 100'000'000;
inline constexpr std::int64_t kGyroStartup_ns = 35'000'000;
inline constexpr std::int64_t kAccelStartup_ns = 20'000'000;
// I2C_MST_RST: wait before using the master again (drivers use 10 ms, no datasheet figure).
inline constexpr std::int64_t kI2cMasterResetWait_ns = 10'000'000;

// ---- Helpers ----

// The register value (or mask) of an address or bit enum.
template <typename E>
  requires std::is_enum_v<E>
constexpr std::uint8_t value(E e) {
  return static_cast<std::uint8_t>(e);
}

// OR of several bits of one register: bits(UserCtrl::FIFO_EN, UserCtrl::I2C_MST_EN).
template <typename E, typename... Es>
  requires(std::is_enum_v<E> && (std::is_same_v<E, Es> && ...))
constexpr std::uint8_t bits(E first, Es... rest) {
  return static_cast<std::uint8_t>(value(first) | (value(rest) | ... | 0));
}

constexpr bool has(std::uint8_t reg, auto bit) { return (reg & value(bit)) != 0; }

constexpr int bank_index(Bank b) { return value(b) >> kBankSelShift; }

// GYRO_CONFIG_1 from its fields; dlpfcfg 0..7 (datasheet GYRO_CONFIG_1 table: 3 dB bandwidths).
constexpr std::uint8_t gyro_config_1(GyroFs fs, std::uint8_t dlpfcfg, bool fchoice) {
  return static_cast<std::uint8_t>(((dlpfcfg << kGyroDlpfcfgShift) & value(GyroConfig1::GYRO_DLPFCFG_MASK)) |
                                   (value(fs) << kGyroFsSelShift) | (fchoice ? value(GyroConfig1::GYRO_FCHOICE) : 0));
}
constexpr GyroFs gyro_fs(std::uint8_t gyro_config_1_value) {
  return static_cast<GyroFs>((gyro_config_1_value & value(GyroConfig1::GYRO_FS_SEL_MASK)) >> kGyroFsSelShift);
}

// ACCEL_CONFIG from its fields; dlpfcfg 0..7 (datasheet ACCEL_CONFIG table).
constexpr std::uint8_t accel_config(AccelFs fs, std::uint8_t dlpfcfg, bool fchoice) {
  return static_cast<std::uint8_t>(((dlpfcfg << kAccelDlpfcfgShift) & value(AccelConfig::ACCEL_DLPFCFG_MASK)) |
                                   (value(fs) << kAccelFsSelShift) | (fchoice ? value(AccelConfig::ACCEL_FCHOICE) : 0));
}
constexpr AccelFs accel_fs(std::uint8_t accel_config_value) {
  return static_cast<AccelFs>((accel_config_value & value(AccelConfig::ACCEL_FS_SEL_MASK)) >> kAccelFsSelShift);
}

constexpr double gyro_sensitivity_lsb_per_dps(GyroFs fs) { return kGyroSensitivityLsbPerDps[value(fs)]; }
constexpr double accel_sensitivity_lsb_per_g(AccelFs fs) { return kAccelSensitivityLsbPerG[value(fs)]; }
constexpr double gyro_full_scale_dps(GyroFs fs) { return kGyroFullScale_dps[value(fs)]; }
constexpr double accel_full_scale_g(AccelFs fs) { return kAccelFullScale_g[value(fs)]; }

// ODR in Hz for a divider (DLPF on).
constexpr double gyro_odr_hz(std::uint8_t gyro_smplrt_div) { return kBaseOdr_hz / (1.0 + gyro_smplrt_div); }
constexpr double accel_odr_hz(std::uint16_t accel_smplrt_div) {
  return kBaseOdr_hz / (1.0 + (accel_smplrt_div & kAccelSmplrtDivMax));
}
// The two accel divider registers for a 12-bit divider.
constexpr std::uint8_t accel_smplrt_div_1(std::uint16_t div) {
  return static_cast<std::uint8_t>((div >> 8) & kAccelSmplrtDiv1Mask);
}
constexpr std::uint8_t accel_smplrt_div_2(std::uint16_t div) { return static_cast<std::uint8_t>(div & 0xFF); }

// TEMP_OUT (raw, signed) -> degC, and the inverse the model uses.
constexpr double temperature_c(std::int16_t temp_out) {
  return (temp_out - kTempRoomOffsetLsb) / kTempSensitivityLsbPerDegC + kTempReference_c;
}
constexpr double temperature_lsb(double temp_c) {
  return (temp_c - kTempReference_c) * kTempSensitivityLsbPerDegC + kTempRoomOffsetLsb;
}

// FIFO bytes per sample for a FIFO_EN_2 / FIFO_EN_1 setting before slave data: 6 for
// the accelerometer, 2 per gyro axis, 2 for the temperature.
constexpr int fifo_sensor_bytes(std::uint8_t fifo_en_2_value) {
  return (has(fifo_en_2_value, FifoEn2::ACCEL_FIFO_EN) ? 6 : 0) + (has(fifo_en_2_value, FifoEn2::GYRO_X_FIFO_EN) ? 2 : 0) +
         (has(fifo_en_2_value, FifoEn2::GYRO_Y_FIFO_EN) ? 2 : 0) + (has(fifo_en_2_value, FifoEn2::GYRO_Z_FIFO_EN) ? 2 : 0) +
         (has(fifo_en_2_value, FifoEn2::TEMP_FIFO_EN) ? 2 : 0);
}

}  // namespace physiod::drivers::imu::icm20948
