// The ICM-20948 + AK09916 register-level device model (see icm20948_model.h). Register
// facts come from icm20948_registers.h (ICM-20948 datasheet DS-000189 rev 1.3) and
// ak09916_registers.h (AK09916 datasheet); behaviour the datasheets leave open is marked
// where the model decides it.
#include "drivers/imu/icm20948/icm20948_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "model/common/units.h"

namespace physiod::drivers::imu {

namespace ak = ak09916;
namespace icm = icm20948;
using icm::Bank0;
using icm::Bank2;
using icm::Bank3;
using icm::value;

namespace {

constexpr double kNsPerS = 1e9;

// Round to the nearest LSB and saturate to [lo, hi]; NaN reads 0.
std::int16_t saturate(double lsb, double lo, double hi) {
  if (std::isnan(lsb)) return 0;
  return static_cast<std::int16_t>(std::llround(std::clamp(lsb, lo, hi)));
}

std::int16_t saturate16(double lsb) { return saturate(lsb, -32768.0, 32767.0); }

constexpr bool measures(ak::Mode m) { return m != ak::Mode::POWER_DOWN; }

constexpr bool valid_mode(std::uint8_t m) {
  switch (static_cast<ak::Mode>(m)) {
    case ak::Mode::POWER_DOWN:
    case ak::Mode::SINGLE:
    case ak::Mode::CONTINUOUS_10HZ:
    case ak::Mode::CONTINUOUS_20HZ:
    case ak::Mode::CONTINUOUS_50HZ:
    case ak::Mode::CONTINUOUS_100HZ:
    case ak::Mode::SELF_TEST: return true;
  }
  return false;
}

// Self-test field, LSB, inside the AK09916 datasheet's self-test judgement ranges
// (HX, HY within +-200, HZ within -1000..-200).
constexpr std::int16_t kSelfTestLsb[3] = {40, -30, -600};

}  // namespace

// =======================================================================================
// AK09916

Ak09916Model::Ak09916Model(MotionTrajectory motion, std::int64_t start_ns)
    : motion_(std::move(motion)), start_ns_(start_ns), now_ns_(start_ns) {
  reset();
}

void Ak09916Model::reset() {
  regs_.fill(0);
  regs_[ak::value(ak::Register::WIA1)] = ak::kCompanyId;
  regs_[ak::value(ak::Register::WIA2)] = ak::kDeviceId;
  pointer_ = 0;
  mode_ = ak::Mode::POWER_DOWN;
  period_ns_ = 0;
  protected_ = false;
  waiting_ = false;
}

std::uint8_t Ak09916Model::next_address(std::uint8_t reg) {
  if (reg == ak::value(ak::Register::ST2)) return ak::value(ak::Register::WIA1);
  if (reg >= ak::value(ak::Register::TS2)) return ak::value(ak::Register::CNTL1);
  return static_cast<std::uint8_t>(reg + 1);
}

void Ak09916Model::write_register(std::uint8_t reg, std::uint8_t v) {
  if (reg == ak::value(ak::Register::CNTL2)) {
    const std::uint8_t m = v & ak::kModeMask;
    if (!valid_mode(m)) return;  // the datasheet prohibits other codes; ignored
    regs_[reg] = m;
    mode_ = static_cast<ak::Mode>(m);
    period_ns_ = ak::continuous_period_ns(mode_);
    if (period_ns_ > 0)
      next_measurement_ns_ = now_ns_ + period_ns_;
    else if (measures(mode_))
      next_measurement_ns_ = now_ns_ + ak::kSingleMeasurement_ns;
    return;
  }
  if (reg == ak::value(ak::Register::CNTL3)) {
    if (v & ak::value(ak::Cntl3::SRST)) reset();  // SRST reads back 0: it self-clears
    return;
  }
  // Everything else is read-only or a test register: writes are ignored.
}

std::uint8_t Ak09916Model::read_register(std::uint8_t reg) {
  const std::uint8_t v = reg < kRegisterCount ? regs_[reg] : 0;
  if (reg >= ak::value(ak::Register::HXL) && reg <= ak::value(ak::Register::TMPS)) {
    protected_ = true;
  } else if (reg == ak::value(ak::Register::ST2)) {
    std::uint8_t& st1 = regs_[ak::value(ak::Register::ST1)];
    st1 = static_cast<std::uint8_t>(st1 & ~(ak::value(ak::St1::DRDY) | ak::value(ak::St1::DOR)));
    protected_ = false;
    if (waiting_) {
      waiting_ = false;
      latch(waiting_data_, waiting_overflow_);
    }
  }
  return v;
}

void Ak09916Model::latch(const std::array<std::uint8_t, 6>& data, bool overflow) {
  std::copy(data.begin(), data.end(), regs_.begin() + ak::value(ak::Register::HXL));
  regs_[ak::value(ak::Register::TMPS)] = 0;
  regs_[ak::value(ak::Register::ST2)] = overflow ? ak::value(ak::St2::HOFL) : 0;
  regs_[ak::value(ak::Register::ST1)] |= ak::value(ak::St1::DRDY);
}

void Ak09916Model::measure(std::int64_t t_ns) {
  ++counters_.measurements;
  std::array<std::int16_t, 3> raw{};
  bool overflow = false;
  if (mode_ == ak::Mode::SELF_TEST) {
    std::copy(std::begin(kSelfTestLsb), std::end(kSelfTestLsb), raw.begin());
  } else {
    const Eigen::Vector3d field_uT = motion_(static_cast<double>(t_ns - start_ns_) / kNsPerS).field_uT;
    double sum_abs_uT = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double h_uT = ak::kAxisSignInIcmFrame[i] * field_uT[i];
      sum_abs_uT += std::abs(h_uT);
      raw[i] = saturate(h_uT / ak::kScale_uT_per_lsb, -ak::kRawMax, ak::kRawMax);
    }
    overflow = force_overflow_ || !(sum_abs_uT <= ak::kRange_uT);
    if (force_overflow_)
      for (auto& r : raw) r = r < 0 ? static_cast<std::int16_t>(-ak::kRawMax) : ak::kRawMax;
  }
  std::array<std::uint8_t, 6> data{};
  for (int i = 0; i < 3; ++i) {
    const auto u = static_cast<std::uint16_t>(raw[i]);
    data[2 * i] = static_cast<std::uint8_t>(u & 0xFF);  // little-endian: L first
    data[2 * i + 1] = static_cast<std::uint8_t>(u >> 8);
  }
  std::uint8_t& st1 = regs_[ak::value(ak::Register::ST1)];
  if (protected_) {
    // A read is in progress: the new data waits for ST2 (datasheet "data protection").
    if (waiting_) {
      st1 |= ak::value(ak::St1::DOR);
      ++counters_.overruns;
    }
    waiting_ = true;
    waiting_data_ = data;
    waiting_overflow_ = overflow;
  } else {
    if (st1 & ak::value(ak::St1::DRDY)) {
      st1 |= ak::value(ak::St1::DOR);
      ++counters_.overruns;
    }
    latch(data, overflow);
  }
  if (period_ns_ == 0) {  // single and self-test end in power-down
    mode_ = ak::Mode::POWER_DOWN;
    regs_[ak::value(ak::Register::CNTL2)] = ak::value(ak::Mode::POWER_DOWN);
  }
}

void Ak09916Model::advance_to(std::int64_t t_ns) {
  while (measures(mode_) && next_measurement_ns_ <= t_ns) {
    now_ns_ = std::max(now_ns_, next_measurement_ns_);
    measure(next_measurement_ns_);
    if (period_ns_ > 0) next_measurement_ns_ += period_ns_;
  }
  now_ns_ = std::max(now_ns_, t_ns);
}

bool Ak09916Model::aux_write(std::uint8_t reg, std::span<const std::uint8_t> data) {
  ++counters_.aux_transfers;
  if (absent_) return false;
  pointer_ = reg;
  for (const std::uint8_t b : data) {
    write_register(pointer_, b);
    pointer_ = next_address(pointer_);
  }
  return true;
}

bool Ak09916Model::aux_read(std::uint8_t reg, std::span<std::uint8_t> out) {
  ++counters_.aux_transfers;
  if (absent_) return false;
  pointer_ = reg;
  for (std::uint8_t& b : out) {
    b = read_register(pointer_);
    pointer_ = next_address(pointer_);
  }
  return true;
}

i2c::I2cStatus Ak09916Model::on_write(std::span<const std::uint8_t> bytes) {
  ++counters_.host_transfers;
  if (absent_) return {i2c::I2cError::no_ack, "AK09916 model: absent"};
  if (!host_reachable_) return {i2c::I2cError::no_ack, "AK09916 model: not on the host bus (ICM-20948 bypass off)"};
  if (bytes.empty()) return {i2c::I2cError::invalid, "AK09916 model: empty write"};
  pointer_ = bytes[0];
  for (const std::uint8_t b : bytes.subspan(1)) {
    write_register(pointer_, b);
    pointer_ = next_address(pointer_);
  }
  return {};
}

i2c::I2cStatus Ak09916Model::on_read(std::span<std::uint8_t> bytes) {
  if (absent_) return {i2c::I2cError::no_ack, "AK09916 model: absent"};
  if (!host_reachable_) return {i2c::I2cError::no_ack, "AK09916 model: not on the host bus (ICM-20948 bypass off)"};
  for (std::uint8_t& b : bytes) {
    b = read_register(pointer_);
    pointer_ = next_address(pointer_);
  }
  return {};
}

// =======================================================================================
// ICM-20948

namespace {

constexpr std::uint8_t kFifoRw = value(Bank0::FIFO_R_W);
constexpr std::uint8_t kBankSel = value(Bank0::REG_BANK_SEL);

// Bank 0 registers a write does not change.
constexpr bool read_only_bank0(std::uint8_t reg) {
  switch (static_cast<Bank0>(reg)) {
    case Bank0::WHO_AM_I:
    case Bank0::I2C_MST_STATUS:
    case Bank0::INT_STATUS:
    case Bank0::INT_STATUS_1:
    case Bank0::INT_STATUS_2:
    case Bank0::INT_STATUS_3:
    case Bank0::FIFO_COUNTH:
    case Bank0::FIFO_COUNTL:
    case Bank0::FIFO_R_W:  // FIFO writes from the host are not modelled
    case Bank0::DATA_RDY_STATUS: return true;
    default: break;
  }
  return reg >= value(Bank0::ACCEL_XOUT_H) && reg <= value(Bank0::EXT_SLV_SENS_DATA_23);
}

}  // namespace

Icm20948Model::Icm20948Model(MotionTrajectory motion, const Icm20948ModelOptions& options)
    : motion_(std::move(motion)),
      options_(options),
      ak_(motion_, options.start_ns),
      now_ns_(options.start_ns),
      base_period_ns_(kNsPerS / icm::kBaseOdr_hz / (1.0 + options.clock_error_ppm * 1e-6)),
      fifo_(static_cast<std::size_t>(std::max(1, options.fifo_size_bytes)), 0) {
  load_defaults();
}

void Icm20948Model::load_defaults() {
  for (auto& bank : regs_) bank.fill(0);
  regs_[0][value(Bank0::WHO_AM_I)] = who_am_i_override_.value_or(icm::kWhoAmI);
  regs_[0][value(Bank0::LP_CONFIG)] = icm::kResetLpConfig;
  regs_[0][value(Bank0::PWR_MGMT_1)] = icm::kResetPwrMgmt1;
  regs_[2][value(Bank2::GYRO_CONFIG_1)] = icm::kResetGyroConfig1;
  regs_[2][value(Bank2::ACCEL_CONFIG)] = icm::kResetAccelConfig;
  bank_ = 0;
  pointer_ = 0;
  clock_running_ = false;
  next_tick_ = 1;
  fifo_head_ = 0;
  fifo_size_ = 0;
  fifo_last_read_ = 0;
  fifo_count_l_latched_ = 0;
  fifo_held_in_reset_ = false;
  slave_offset_.fill(0);
  slave_length_.fill(0);
  slave4_pending_ = false;
  int_pin_high_ = false;
  update_bypass();
}

void Icm20948Model::device_reset() {
  load_defaults();
  ++counters_.resets;
  unresponsive_until_ns_ = now_ns_ + options_.reset_unresponsive_ns;
}

void Icm20948Model::set_who_am_i(std::optional<std::uint8_t> who_am_i) {
  who_am_i_override_ = who_am_i;
  regs_[0][value(Bank0::WHO_AM_I)] = who_am_i.value_or(icm::kWhoAmI);
}

double Icm20948Model::gyro_odr_hz() const {
  return kNsPerS / base_period_ns_ / (1.0 + regs_[2][value(Bank2::GYRO_SMPLRT_DIV)]);
}

double Icm20948Model::accel_odr_hz() const {
  const int div = ((regs_[2][value(Bank2::ACCEL_SMPLRT_DIV_1)] & icm::kAccelSmplrtDiv1Mask) << 8) |
                  regs_[2][value(Bank2::ACCEL_SMPLRT_DIV_2)];
  return kNsPerS / base_period_ns_ / (1.0 + div);
}

// ---- host transfers ----

i2c::I2cStatus Icm20948Model::refuse_if_faulty() {
  if (stuck_) return {i2c::I2cError::timeout, "ICM-20948 model: stuck (SCL held low)"};
  if (timeout_next_ > 0) {
    --timeout_next_;
    return {i2c::I2cError::timeout, "ICM-20948 model: injected timeout"};
  }
  if (no_ack_next_ > 0) {
    --no_ack_next_;
    return {i2c::I2cError::no_ack, "ICM-20948 model: injected no acknowledge"};
  }
  if (now_ns_ < unresponsive_until_ns_) return {i2c::I2cError::no_ack, "ICM-20948 model: starting up after reset"};
  return {};
}

i2c::I2cStatus Icm20948Model::on_write(std::span<const std::uint8_t> bytes) {
  ++counters_.transfers;
  i2c::I2cStatus st = refuse_if_faulty();
  current_refusal_ = st.error;
  if (!st) {
    ++counters_.refused_transfers;
    return st;
  }
  if (bytes.empty()) return {i2c::I2cError::invalid, "ICM-20948 model: empty write"};
  // On I2C the register address is 7 bits (bit 7 is SPI's read flag).
  pointer_ = bytes[0] & 0x7F;
  for (const std::uint8_t b : bytes.subspan(1)) {
    const std::uint8_t reg = pointer_;
    const bool stays = bank_ == 0 && reg == kFifoRw;
    write_register(reg, b);
    if (!stays) pointer_ = static_cast<std::uint8_t>((pointer_ + 1) & 0x7F);
  }
  return {};
}

i2c::I2cStatus Icm20948Model::on_read(std::span<std::uint8_t> bytes) {
  if (current_refusal_ != i2c::I2cError::none)
    return {current_refusal_, "ICM-20948 model: transfer refused at its write phase"};
  if (stuck_) return {i2c::I2cError::timeout, "ICM-20948 model: stuck (SCL held low)"};
  for (std::uint8_t& b : bytes) {
    b = read_register(pointer_);
    if (!(bank_ == 0 && pointer_ == kFifoRw)) pointer_ = static_cast<std::uint8_t>((pointer_ + 1) & 0x7F);
  }
  if (regs_[0][value(Bank0::INT_PIN_CFG)] & value(icm::IntPinCfg::INT_ANYRD_2CLEAR)) {
    regs_[0][value(Bank0::INT_STATUS)] = 0;
    regs_[0][value(Bank0::INT_STATUS_1)] = 0;
    regs_[0][value(Bank0::INT_STATUS_2)] = 0;
    regs_[0][value(Bank0::INT_STATUS_3)] = 0;
  }
  update_int_pin();
  return {};
}

std::uint8_t Icm20948Model::read_register(std::uint8_t reg) {
  if (reg == kBankSel) return static_cast<std::uint8_t>(bank_ << icm::kBankSelShift);
  auto& r = regs_[static_cast<std::size_t>(bank_)];
  const std::uint8_t v = r[reg];
  if (bank_ != 0) return v;
  switch (static_cast<Bank0>(reg)) {
    // Status registers clear on read (datasheet INT_STATUS*, I2C_MST_STATUS descriptions).
    case Bank0::INT_STATUS:
    case Bank0::INT_STATUS_1:
    case Bank0::INT_STATUS_2:
    case Bank0::INT_STATUS_3:
    case Bank0::I2C_MST_STATUS: r[reg] = 0; return v;
    case Bank0::DATA_RDY_STATUS:
      r[reg] = static_cast<std::uint8_t>(v & ~value(icm::DataRdyStatus::RAW_DATA_RDY));
      return v;
    // FIFO_COUNTH returns FIFO_CNT[12:8] and latches FIFO_CNT[7:0] for FIFO_COUNTL.
    case Bank0::FIFO_COUNTH:
      fifo_count_l_latched_ = static_cast<std::uint8_t>(fifo_size_ & 0xFF);
      return static_cast<std::uint8_t>((fifo_size_ >> 8) & icm::kFifoCountHMask);
    case Bank0::FIFO_COUNTL: return fifo_count_l_latched_;
    case Bank0::FIFO_R_W: return fifo_pop();
    default: return v;
  }
}

void Icm20948Model::write_register(std::uint8_t reg, std::uint8_t v) {
  if (reg == kBankSel) {
    bank_ = (v & icm::kBankSelMask) >> icm::kBankSelShift;
    for (auto& bank : regs_) bank[kBankSel] = static_cast<std::uint8_t>(v & icm::kBankSelMask);
    return;
  }
  auto& r = regs_[static_cast<std::size_t>(bank_)];
  if (bank_ == 0) {
    if (read_only_bank0(reg)) return;
    switch (static_cast<Bank0>(reg)) {
      case Bank0::PWR_MGMT_1:
        if (v & value(icm::PwrMgmt1::DEVICE_RESET)) {
          device_reset();
          return;
        }
        r[reg] = v;
        update_clock();
        return;
      case Bank0::USER_CTRL:
        r[reg] = static_cast<std::uint8_t>(
            v & ~icm::bits(icm::UserCtrl::DMP_RST, icm::UserCtrl::SRAM_RST, icm::UserCtrl::I2C_MST_RST));
        if (v & value(icm::UserCtrl::I2C_MST_RST)) slave4_pending_ = false;
        update_bypass();
        return;
      case Bank0::INT_PIN_CFG:
        r[reg] = v;
        update_bypass();
        update_int_pin();
        return;
      case Bank0::FIFO_RST:
        r[reg] = static_cast<std::uint8_t>(v & value(icm::FifoRst::FIFO_RESET));
        // FIFO 0 (the only one outside the DMP) follows bit 0: held empty while asserted.
        fifo_held_in_reset_ = (v & 0x01) != 0;
        if (fifo_held_in_reset_) {
          fifo_head_ = 0;
          fifo_size_ = 0;
        }
        return;
      default:
        r[reg] = v;
        if (reg == value(Bank0::INT_ENABLE) || reg == value(Bank0::INT_ENABLE_1) || reg == value(Bank0::INT_ENABLE_2))
          update_int_pin();
        return;
    }
  }
  if (bank_ == 3) {
    if (reg == value(Bank3::I2C_SLV4_DI)) return;  // read-only
    r[reg] = v;
    if (reg == value(Bank3::I2C_SLV4_CTRL) && (v & value(icm::I2cSlv4Ctrl::I2C_SLV4_EN))) slave4_pending_ = true;
    return;
  }
  r[reg] = v;
}

void Icm20948Model::update_clock() {
  const std::uint8_t pm1 = regs_[0][value(Bank0::PWR_MGMT_1)];
  const bool running = !(pm1 & value(icm::PwrMgmt1::SLEEP)) &&
                       (pm1 & value(icm::PwrMgmt1::CLKSEL_MASK)) != value(icm::PwrMgmt1::CLKSEL_STOP);
  if (running && !clock_running_) {
    clock_start_ns_ = now_ns_;
    next_tick_ = 1;
  }
  clock_running_ = running;
}

void Icm20948Model::update_bypass() {
  const bool bypass = (regs_[0][value(Bank0::INT_PIN_CFG)] & value(icm::IntPinCfg::BYPASS_EN)) != 0;
  const bool master = (regs_[0][value(Bank0::USER_CTRL)] & value(icm::UserCtrl::I2C_MST_EN)) != 0;
  ak_.set_host_reachable(bypass && !master);
}

// ---- time ----

std::int64_t Icm20948Model::tick_time(std::int64_t k) const {
  return clock_start_ns_ + std::llround(static_cast<double>(k) * base_period_ns_);
}

void Icm20948Model::advance_to(std::int64_t t_ns) {
  if (t_ns <= now_ns_) return;
  while (spontaneous_reset_ns_ && *spontaneous_reset_ns_ <= t_ns) {
    const std::int64_t t_reset = std::max(*spontaneous_reset_ns_, now_ns_);
    spontaneous_reset_ns_.reset();
    run_until(t_reset);
    device_reset();
    ak_.reset();
    ++counters_.spontaneous_resets;
  }
  run_until(t_ns);
}

void Icm20948Model::run_until(std::int64_t t_ns) {
  // A data-ready callback may run transfers (and so stop the clock): re-check each tick.
  while (clock_running_) {
    const std::int64_t t_k = tick_time(next_tick_);
    if (t_k > t_ns) break;
    now_ns_ = t_k;
    const std::int64_t k = next_tick_++;
    tick(k, t_k);
  }
  now_ns_ = std::max(now_ns_, t_ns);
  ak_.advance_to(now_ns_);
}

void Icm20948Model::tick(std::int64_t k, std::int64_t t_ns) {
  const std::uint8_t pm2 = regs_[0][value(Bank0::PWR_MGMT_2)];
  const bool gyro_on = (pm2 & value(icm::PwrMgmt2::DISABLE_GYRO)) == 0;
  const bool accel_on = (pm2 & value(icm::PwrMgmt2::DISABLE_ACCEL)) == 0;
  const auto& r2 = regs_[2];
  const std::int64_t gyro_div = r2[value(Bank2::GYRO_SMPLRT_DIV)];
  const std::int64_t accel_div =
      ((r2[value(Bank2::ACCEL_SMPLRT_DIV_1)] & icm::kAccelSmplrtDiv1Mask) << 8) | r2[value(Bank2::ACCEL_SMPLRT_DIV_2)];
  const bool gyro_due = gyro_on && k % (gyro_div + 1) == 0;
  const bool accel_due = accel_on && k % (accel_div + 1) == 0;
  if (gyro_due || accel_due) {
    const MotionState m = motion_(static_cast<double>(t_ns - options_.start_ns) / kNsPerS);
    sample(t_ns, m, accel_due, gyro_due, gyro_on ? gyro_due : accel_due);
  }
  if (slave4_pending_ && (regs_[0][value(Bank0::USER_CTRL)] & value(icm::UserCtrl::I2C_MST_EN))) run_slave4(t_ns);
}

void Icm20948Model::put_be16(std::uint8_t reg, std::int16_t v) {
  const auto u = static_cast<std::uint16_t>(v);
  regs_[0][reg] = static_cast<std::uint8_t>(u >> 8);
  regs_[0][reg + 1] = static_cast<std::uint8_t>(u & 0xFF);
}

void Icm20948Model::sample(std::int64_t t_ns, const MotionState& m, bool accel, bool gyro, bool event) {
  const auto& r2 = regs_[2];
  if (accel) {
    ++counters_.accel_samples;
    const double lsb_per_mps2 =
        icm::accel_sensitivity_lsb_per_g(icm::accel_fs(r2[value(Bank2::ACCEL_CONFIG)])) / kStandardGravity_mps2;
    for (int i = 0; i < 3; ++i)
      put_be16(static_cast<std::uint8_t>(value(Bank0::ACCEL_XOUT_H) + 2 * i),
               saturate16(m.specific_force_mps2[i] * lsb_per_mps2));
  }
  if (gyro) {
    const double lsb_per_rps = icm::gyro_sensitivity_lsb_per_dps(icm::gyro_fs(r2[value(Bank2::GYRO_CONFIG_1)])) *
                               (kDegPerRad);
    for (int i = 0; i < 3; ++i)
      put_be16(static_cast<std::uint8_t>(value(Bank0::GYRO_XOUT_H) + 2 * i),
               saturate16(m.angular_rate_rps[i] * lsb_per_rps));
  }
  if (!event) return;
  ++counters_.samples;
  if (!(regs_[0][value(Bank0::PWR_MGMT_1)] & value(icm::PwrMgmt1::TEMP_DIS)))
    put_be16(value(Bank0::TEMP_OUT_H), saturate16(icm::temperature_lsb(m.temp_c)));
  run_slaves(t_ns);
  fifo_write_sample();
  regs_[0][value(Bank0::INT_STATUS_1)] |= value(icm::IntStatus1::RAW_DATA_0_RDY_INT);
  regs_[0][value(Bank0::DATA_RDY_STATUS)] |= 0x01;  // RAW_DATA_RDY bit for sensor set 0
  if (regs_[0][value(Bank0::INT_ENABLE_1)] & value(icm::IntEnable1::RAW_DATA_0_RDY_EN)) raise_interrupt(t_ns);
}

// ---- the auxiliary I2C master ----

void Icm20948Model::run_slaves(std::int64_t t_ns) {
  if (!(regs_[0][value(Bank0::USER_CTRL)] & value(icm::UserCtrl::I2C_MST_EN))) {
    slave_length_.fill(0);
    return;  // EXT_SLV_SENS_DATA keeps what it had
  }
  ak_.advance_to(t_ns);
  const auto& r3 = regs_[3];
  int offset = 0;
  for (int n = 0; n < 4; ++n) {
    const int base = value(Bank3::I2C_SLV0_ADDR) + 4 * n;
    const std::uint8_t addr = r3[base];
    const std::uint8_t reg = r3[base + 1];
    const std::uint8_t ctrl = r3[base + 2];
    const std::uint8_t data_out = r3[base + 3];
    slave_length_[n] = 0;
    if (!(ctrl & value(icm::I2cSlvCtrl::I2C_SLV_EN))) continue;
    const bool to_ak = (addr & value(icm::I2cSlvAddr::I2C_ID_MASK)) == ak::kI2cAddress;
    bool acked = false;
    if (addr & value(icm::I2cSlvAddr::I2C_SLV_RNW)) {
      const int len = std::min<int>(ctrl & value(icm::I2cSlvCtrl::I2C_SLV_LENG_MASK), icm::kExtSlvSensDataCount - offset);
      if (len <= 0) continue;
      const std::span<std::uint8_t> out(regs_[0].data() + value(Bank0::EXT_SLV_SENS_DATA_00) + offset,
                                        static_cast<std::size_t>(len));
      acked = to_ak && ak_.aux_read(reg, out);
      if (!acked) std::fill(out.begin(), out.end(), 0);
      if (acked && (ctrl & value(icm::I2cSlvCtrl::I2C_SLV_BYTE_SW)))
        for (int i = 0; i + 1 < len; i += 2) std::swap(out[i], out[i + 1]);
      slave_offset_[n] = offset;
      slave_length_[n] = len;
      offset += len;
    } else {
      const std::uint8_t one[1] = {data_out};
      acked = to_ak && ak_.aux_write(reg, one);
    }
    if (!acked) {
      regs_[0][value(Bank0::I2C_MST_STATUS)] |= static_cast<std::uint8_t>(value(icm::I2cMstStatus::I2C_SLV0_NACK) << n);
      ++counters_.slave_nacks;
    }
  }
}

void Icm20948Model::run_slave4(std::int64_t t_ns) {
  slave4_pending_ = false;
  ak_.advance_to(t_ns);
  auto& r3 = regs_[3];
  const std::uint8_t addr = r3[value(Bank3::I2C_SLV4_ADDR)];
  const std::uint8_t reg = r3[value(Bank3::I2C_SLV4_REG)];
  const std::uint8_t ctrl = r3[value(Bank3::I2C_SLV4_CTRL)];
  const bool to_ak = (addr & value(icm::I2cSlvAddr::I2C_ID_MASK)) == ak::kI2cAddress;
  bool acked = false;
  if (addr & value(icm::I2cSlvAddr::I2C_SLV_RNW)) {
    std::uint8_t in[1] = {0};
    acked = to_ak && ak_.aux_read(reg, in);
    if (acked) r3[value(Bank3::I2C_SLV4_DI)] = in[0];
  } else {
    const std::uint8_t one[1] = {r3[value(Bank3::I2C_SLV4_DO)]};
    acked = to_ak && ak_.aux_write(reg, one);
  }
  std::uint8_t& status = regs_[0][value(Bank0::I2C_MST_STATUS)];
  if (!acked) {
    status |= value(icm::I2cMstStatus::I2C_SLV4_NACK);
    ++counters_.slave_nacks;
  }
  status |= value(icm::I2cMstStatus::I2C_SLV4_DONE);
  r3[value(Bank3::I2C_SLV4_CTRL)] = static_cast<std::uint8_t>(ctrl & ~value(icm::I2cSlv4Ctrl::I2C_SLV4_EN));
  if (ctrl & value(icm::I2cSlv4Ctrl::I2C_SLV4_INT_EN)) {
    regs_[0][value(Bank0::INT_STATUS)] |= value(icm::IntStatus::I2C_MST_INT);
    if (regs_[0][value(Bank0::INT_ENABLE)] & value(icm::IntEnable::I2C_MST_INT_EN)) raise_interrupt(t_ns);
  }
}

// ---- FIFO ----

void Icm20948Model::fifo_write_sample() {
  const auto& r0 = regs_[0];
  if (!(r0[value(Bank0::USER_CTRL)] & value(icm::UserCtrl::FIFO_EN)) || fifo_held_in_reset_) return;
  const std::uint8_t en2 = r0[value(Bank0::FIFO_EN_2)];
  const std::uint8_t en1 = r0[value(Bank0::FIFO_EN_1)];
  std::array<std::uint8_t, 14 + icm::kExtSlvSensDataCount> record{};
  std::size_t n = 0;
  const auto append = [&](Bank0 first, int count) {
    const auto* src = r0.data() + value(first);
    std::copy(src, src + count, record.begin() + static_cast<std::ptrdiff_t>(n));
    n += static_cast<std::size_t>(count);
  };
  // Register order (datasheet FIFO_EN_2; ArduPilot's 14-byte ICM-20948 records agree).
  if (icm::has(en2, icm::FifoEn2::ACCEL_FIFO_EN)) append(Bank0::ACCEL_XOUT_H, 6);
  if (icm::has(en2, icm::FifoEn2::GYRO_X_FIFO_EN)) append(Bank0::GYRO_XOUT_H, 2);
  if (icm::has(en2, icm::FifoEn2::GYRO_Y_FIFO_EN)) append(Bank0::GYRO_YOUT_H, 2);
  if (icm::has(en2, icm::FifoEn2::GYRO_Z_FIFO_EN)) append(Bank0::GYRO_ZOUT_H, 2);
  if (icm::has(en2, icm::FifoEn2::TEMP_FIFO_EN)) append(Bank0::TEMP_OUT_H, 2);
  for (int s = 0; s < 4; ++s) {
    if (!(en1 & (1u << s)) || slave_length_[s] == 0) continue;
    const auto* src = r0.data() + value(Bank0::EXT_SLV_SENS_DATA_00) + slave_offset_[s];
    std::copy(src, src + slave_length_[s], record.begin() + static_cast<std::ptrdiff_t>(n));
    n += static_cast<std::size_t>(slave_length_[s]);
  }
  if (n > 0) fifo_push(std::span<const std::uint8_t>(record.data(), n));
}

void Icm20948Model::fifo_push(std::span<const std::uint8_t> bytes) {
  const int capacity = static_cast<int>(fifo_.size());
  const bool snapshot = (regs_[0][value(Bank0::FIFO_MODE)] & 0x01) != 0;  // FIFO 0's mode bit
  bool overflow = false;
  for (const std::uint8_t b : bytes) {
    if (fifo_size_ == capacity) {
      overflow = true;
      if (snapshot) break;  // a full snapshot FIFO takes nothing more
      fifo_head_ = (fifo_head_ + 1) % capacity;  // stream: the oldest byte goes
      --fifo_size_;
    }
    fifo_[static_cast<std::size_t>((fifo_head_ + fifo_size_) % capacity)] = b;
    ++fifo_size_;
    ++counters_.fifo_bytes_written;
  }
  if (overflow) {
    ++counters_.fifo_overflows;
    regs_[0][value(Bank0::INT_STATUS_2)] |= 0x01;  // FIFO_OVERFLOW_INT for FIFO 0
    if (regs_[0][value(Bank0::INT_ENABLE_2)] & 0x01) raise_interrupt(now_ns_);
  }
}

std::uint8_t Icm20948Model::fifo_pop() {
  // An empty FIFO repeats the last byte read (as the MPU-6000/9250 register maps say;
  // DS-000189 does not say).
  if (fifo_size_ == 0) return fifo_last_read_;
  fifo_last_read_ = fifo_[static_cast<std::size_t>(fifo_head_)];
  fifo_head_ = (fifo_head_ + 1) % static_cast<int>(fifo_.size());
  --fifo_size_;
  return fifo_last_read_;
}

// ---- the INT pin ----

void Icm20948Model::raise_interrupt(std::int64_t t_ns) {
  const bool latched = (regs_[0][value(Bank0::INT_PIN_CFG)] & value(icm::IntPinCfg::INT1_LATCH__EN)) != 0;
  if (latched && int_pin_high_) return;  // still held: no new edge
  int_pin_high_ = latched;               // a pulse (50 us) ends by itself
  ++counters_.interrupts;
  if (data_ready_) data_ready_(t_ns);
}

// In latch mode the pin's level is "an enabled status is set": a status cleared lowers
// it, latching or enabling with a status pending raises it (an edge, at the current time).
void Icm20948Model::update_int_pin() {
  const auto& r0 = regs_[0];
  if (!(r0[value(Bank0::INT_PIN_CFG)] & value(icm::IntPinCfg::INT1_LATCH__EN))) {
    int_pin_high_ = false;
    return;
  }
  const bool was_high = int_pin_high_;
  int_pin_high_ = (r0[value(Bank0::INT_STATUS_1)] & r0[value(Bank0::INT_ENABLE_1)] &
                   value(icm::IntEnable1::RAW_DATA_0_RDY_EN)) != 0 ||
                  (r0[value(Bank0::INT_STATUS_2)] & r0[value(Bank0::INT_ENABLE_2)] & 0x1F) != 0 ||
                  (r0[value(Bank0::INT_STATUS)] & r0[value(Bank0::INT_ENABLE)] & value(icm::IntEnable::I2C_MST_INT_EN)) != 0;
  if (int_pin_high_ && !was_high) {
    ++counters_.interrupts;
    if (data_ready_) data_ready_(now_ns_);
  }
}

}  // namespace physiod::drivers::imu
