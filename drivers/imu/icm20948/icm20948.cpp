// The ICM-20948 driver's state machine and bus access (see icm20948.h): probe, reset,
// the configuration program (icm20948_config.h), streaming with its re-checks, backoff;
// the direct and FIFO reads, whose frames icm20948_samples.h parses. Register facts:
// icm20948_registers.h and ak09916_registers.h (ICM-20948 datasheet DS-000189 rev 1.3:
// register map and user bank register descriptions; AK09916 datasheet section 9).
#include "drivers/imu/icm20948/icm20948.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace physiod::drivers::imu {

namespace reg = icm20948;
namespace ak = ak09916;
using reg::Bank;
using reg::Bank0;
using reg::Bank3;
using reg::value;

namespace {

// Waits and limits of the state machine (ours, not the datasheet's).
constexpr std::int64_t kResetPollInterval_ns = 10'000'000;     // re-read PWR_MGMT_1 while the reset runs
constexpr std::int64_t kResetGiveUp_ns = 1'000'000'000;        // a reset not done by then is retried
constexpr std::int64_t kSlave4MinTimeout_ns = 50'000'000;      // slave 4 runs on the sample clock
constexpr int kStallPeriods = 20;
constexpr int kMaxConfigureAttempts = 3;
constexpr std::int64_t kConfigureRetry_ns = 10'000'000;

std::string ms_text(std::int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f ms", static_cast<double>(ns) / 1e6);
  return buf;
}

}  // namespace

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
  rates_ = icm20948_rates(config_);
  scale_ = sample_scale(config_.accel_fs, config_.gyro_fs);
  build_program();
}

std::string Icm20948::where() const { return hex_byte(config_.address) + " on " + std::string(bus_.name()); }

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
  return rates_.fifo_mode ? rates_.odr_hz / static_cast<double>(frames_per_read_) : rates_.odr_hz;
}

std::int64_t Icm20948::next_poll_ns() const {
  switch (state_) {
    case State::not_started: return std::numeric_limits<std::int64_t>::min();
    case State::waiting_reset:
    case State::configuring:
    case State::backoff: return due_ns_;
    case State::streaming: {
      const std::int64_t stall_ns = std::max<std::int64_t>(config_.stall_ns, kStallPeriods * rates_.period_ns);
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
  if (!st) return transfer_failed(st, "read of " + hex_byte(r));
  consecutive_errors_ = 0;
  return true;
}

bool Icm20948::write_reg(Bank bank, std::uint8_t r, std::uint8_t v) {
  if (!select_bank(bank)) return false;
  const std::uint8_t out[2] = {r, v};
  ++counters_.transfers;
  const i2c::I2cStatus st = bus_.write(config_.address, out);
  if (!st) return transfer_failed(st, "write of " + hex_byte(r));
  consecutive_errors_ = 0;
  return true;
}

// ---- The configuration program ---------------------------------------------------------

void Icm20948::build_program() {
  mag_active_ = config_.magnetometer && !mag_failed_;
  Icm20948Program p = configuration_program(config_, rates_, mag_active_);
  frame_bytes_ = p.frame_bytes;
  frames_per_read_ = p.frames_per_read;
  settings_ = std::move(p.settings);
  program_ = std::move(p.steps);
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
      const std::int64_t stall_ns = std::max<std::int64_t>(config_.stall_ns, kStallPeriods * rates_.period_ns);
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
    refuse("WHO_AM_I " + hex_byte(who) + " at " + where() + ": not an ICM-20948 (want " + hex_byte(reg::kWhoAmI) + ")");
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
    lose(now_ns, "WHO_AM_I " + hex_byte(who) + " at " + where() + " after reset (want " + hex_byte(reg::kWhoAmI) + ")");
    return;
  }
  if (pwr != reg::kResetPwrMgmt1) {
    if (now_ns - reset_at_ns_ > kResetGiveUp_ns) {
      lose(now_ns, "reset of " + where() + " did not complete: PWR_MGMT_1 reads " + hex_byte(pwr));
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
        message_ = std::string(s.what) + " reads " + hex_byte(di) + " (want " + hex_byte(s.value) + ")";
        return StepResult::failed;
      }
      return StepResult::done;
    }
    case Step::Kind::verify:
      for (const Icm20948Setting& e : settings_) {
        std::uint8_t v = 0;
        if (!read_regs(e.bank, e.reg, std::span<std::uint8_t>(&v, 1))) return StepResult::failed;
        if ((v & e.mask) != e.value) {
          message_ = std::string(e.name) + " reads " + hex_byte(v) + " after configuring, wrote " + hex_byte(e.value) +
                     " (mask " + hex_byte(e.mask) + ")";
          return StepResult::failed;
        }
      }
      return StepResult::done;
  }
  return StepResult::failed;
}

std::int64_t Icm20948::slave4_timeout_ns() const {
  return std::max<std::int64_t>(kSlave4MinTimeout_ns, 3 * rates_.period_ns);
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
  if (rates_.fifo_mode && !reset_fifo()) {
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
  std::snprintf(buf, sizeof buf, "streaming at %.1f Hz (%s, %s) from %s%s", rates_.odr_hz, rates_.fifo_mode ? "FIFO" : "direct",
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
        lose(now_ns, "WHO_AM_I at " + where() + " changed to " + hex_byte(v));
        return;
      }
      continue;
    }
    const Icm20948Setting& e = settings_[k];
    if (!read_regs(e.bank, e.reg, std::span<std::uint8_t>(&v, 1))) return;
    if ((v & e.mask) != e.value) {
      reconfigure(now_ns, std::string(e.name) + " reads " + hex_byte(v) + ", configured " + hex_byte(e.value));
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
  const std::size_t n = rates_.fifo_mode ? read_fifo(edges, line_missed, now_ns, out) : read_direct(edges, line_missed, out);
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
      if (2 * dt > 3 * rates_.period_ns)
        gaps += static_cast<std::uint64_t>(std::llround(static_cast<double>(dt) / rates_.exact_period_ns)) - 1;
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
    const double periods = static_cast<double>(t_ns - *last_sample_ns_) / rates_.exact_period_ns;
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
  std::uint8_t frame[kFrameSensorBytes + kFrameMagBytes];
  if (!read_regs(Bank::USER_BANK_0, value(Bank0::ACCEL_XOUT_H), std::span<std::uint8_t>(frame, frame_bytes_))) {
    ++next_sequence_;  // this one is lost too
    return 0;
  }
  out.push_back(decode(std::span<const std::uint8_t>(frame, frame_bytes_), edges.back().timestamp_ns));
  return 1;
}

std::size_t Icm20948::read_fifo(std::span<const gpio::Edge> edges, std::uint64_t line_missed, std::int64_t now_ns,
                                std::vector<ImuSample>& out) {
  const std::int64_t read_interval_ns = static_cast<std::int64_t>(frames_per_read_) * rates_.period_ns;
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
    newest_ns = (edges.empty() ? now_ns : edges.back().timestamp_ns) - rates_.period_ns / 2;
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
    std::int64_t t = newest_ns - std::llround(static_cast<double>(k - 1 - i) * rates_.exact_period_ns);
    if (last_sample_ns_ && t <= *last_sample_ns_) t = *last_sample_ns_ + 1;  // timer estimates: stay monotonic
    out.push_back(decode(std::span<const std::uint8_t>(buffer_).subspan(i * frame_bytes_, frame_bytes_), t));
  }
  return k;
}

ImuSample Icm20948::decode(std::span<const std::uint8_t> frame, std::int64_t t_ns) {
  const Icm20948Frame f = parse_frame(frame);
  if (f.mag_fresh) ++counters_.mag_samples;
  if (f.mag_fresh && f.mag_overflow) ++counters_.mag_overflows;
  if (f.mag_overrun) ++counters_.mag_overruns;
  ++counters_.samples;
  return make_sample(f, t_ns, next_sequence(t_ns), scale_);
}

}  // namespace physiod::drivers::imu
