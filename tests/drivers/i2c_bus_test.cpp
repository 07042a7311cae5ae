// The I2C layer: the i2c-dev backend (linux_i2c_bus.h) run through its syscall seam
// (syscalls.h: DeviceSyscalls decodes each I2C_RDWR and routes it to a device), so the
// struct i2c_msg it builds is what is checked; errno -> I2cError after Linux
// Documentation/i2c/fault-codes.rst and the retry policy; the simulated bus
// (simulated_bus.h) with its fault injection. The device is a small register file with
// auto-increment (burst reads and writes, DS-000189 rev 1.3 section 6.3) holding the
// ICM-20948's WHO_AM_I (user bank 0 register 0x00 = 0xEA; register map section 7.1,
// bank 0 register descriptions section 8).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <linux/i2c.h>
#include <sys/stat.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "drivers/i2c/i2c_bus.h"
#include "drivers/i2c/i2c_device.h"
#include "drivers/i2c/linux_i2c_bus.h"
#include "drivers/i2c/simulated_bus.h"
#include "drivers/i2c/syscalls.h"

namespace physiod::drivers::i2c {
namespace {

constexpr std::uint8_t kImuAddress = 0x68;  // ICM-20948 slave address 0b110100X, X = AD0 low (DS-000189 section 6)
constexpr std::uint8_t kWhoAmIRegister = 0x00;
constexpr std::uint8_t kWhoAmIValue = 0xEA;
constexpr std::uint8_t kAccelXoutH = 0x2D;  // first of ACCEL_XOUT_H .. GYRO_ZOUT_L (bank 0)
constexpr std::uint8_t kPwrMgmt1 = 0x06;

// A register-mapped chip as i2c_device.h describes it: a write sets the register pointer
// (first byte) and stores the rest at it, auto-incrementing; a read returns from the
// pointer on, auto-incrementing. 128 registers, the pointer wraps.
class RegisterFile final : public I2cDevice {
 public:
  RegisterFile() {
    regs[kWhoAmIRegister] = kWhoAmIValue;
    for (int i = 0; i < 12; ++i) regs[kAccelXoutH + i] = static_cast<std::uint8_t>(0x10 + i);
  }
  I2cStatus on_write(std::span<const std::uint8_t> bytes) override {
    ++writes;
    if (nack) return {I2cError::no_ack, "register file: NACK"};
    pointer = bytes[0] & 0x7F;
    for (std::size_t i = 1; i < bytes.size(); ++i) regs[next()] = bytes[i];
    return {};
  }
  I2cStatus on_read(std::span<std::uint8_t> bytes) override {
    ++reads;
    for (std::uint8_t& b : bytes) b = regs[next()];
    return {};
  }
  std::array<std::uint8_t, 128> regs{};
  std::uint8_t pointer = 0;
  bool nack = false;
  int writes = 0;
  int reads = 0;

 private:
  std::uint8_t next() {
    const std::uint8_t p = pointer;
    pointer = static_cast<std::uint8_t>((pointer + 1) & 0x7F);
    return p;
  }
};

// ---- names and the errno table ---------------------------------------------------------

TEST(I2cError, NamesEveryValue) {
  EXPECT_EQ(to_string(I2cError::none), "none");
  EXPECT_EQ(to_string(I2cError::no_ack), "no_ack");
  EXPECT_EQ(to_string(I2cError::timeout), "timeout");
  EXPECT_EQ(to_string(I2cError::bus_error), "bus_error");
  EXPECT_EQ(to_string(I2cError::device_gone), "device_gone");
  EXPECT_EQ(to_string(I2cError::unsupported), "unsupported");
  EXPECT_EQ(to_string(I2cError::invalid), "invalid");
}

TEST(I2cErrno, MapsAsFaultCodesSays) {
  const struct {
    int e;
    I2cError want;
  } cases[] = {
      {0, I2cError::none},
      {ENXIO, I2cError::no_ack},         {EREMOTEIO, I2cError::no_ack},
      {ETIMEDOUT, I2cError::timeout},
      {EAGAIN, I2cError::bus_error},     {EIO, I2cError::bus_error},
      {EPROTO, I2cError::bus_error},     {EBUSY, I2cError::bus_error},
      {ENODEV, I2cError::device_gone},   {EBADF, I2cError::device_gone},
      {ENOENT, I2cError::device_gone},
      {EOPNOTSUPP, I2cError::unsupported},
      {EINVAL, I2cError::invalid},
      {EOVERFLOW, I2cError::bus_error},  // unknown: transient, bounded retries
  };
  for (const auto& c : cases)
    EXPECT_EQ(i2c_error_from_errno(c.e), c.want) << strerrorname_np(c.e);
}

// ---- the i2c-dev backend through DeviceSyscalls ----------------------------------------

struct Rig {
  RegisterFile device;
  DeviceSyscalls adapter{device, kImuAddress};
  std::unique_ptr<LinuxI2cBus> bus;
  explicit Rig(LinuxI2cBusOptions options = {}) {
    LinuxI2cBusOpened opened = open_linux_i2c_bus("/dev/i2c-1", options, adapter.table());
    EXPECT_TRUE(opened.bus) << opened.message;
    bus = std::move(opened.bus);
  }
  I2cStatus who_am_i(std::uint8_t& value, std::uint8_t address = kImuAddress) {
    const std::uint8_t reg = kWhoAmIRegister;
    return bus->write_read(address, {&reg, 1}, {&value, 1});
  }
};

TEST(I2cLinuxBus, OpensReadWriteCloseOnExecAndChecksFunctionality) {
  Rig rig;
  ASSERT_TRUE(rig.bus);
  EXPECT_EQ(rig.adapter.open_calls(), 1);
  EXPECT_EQ(rig.adapter.last_open_flags(), O_RDWR | O_CLOEXEC);
  EXPECT_EQ(rig.adapter.funcs_calls(), 1);
  EXPECT_NE(rig.bus->functionality() & I2C_FUNC_I2C, 0u);
  EXPECT_EQ(rig.bus->name(), "/dev/i2c-1");
  rig.bus.reset();
  EXPECT_EQ(rig.adapter.close_calls(), 1);
  EXPECT_FALSE(rig.adapter.is_open());
  EXPECT_TRUE(rig.adapter.violations().empty());
}

TEST(I2cLinuxBus, RefusesAnSmbusOnlyAdapter) {
  RegisterFile device;
  DeviceSyscalls adapter(device, kImuAddress,
                         {.path = "/dev/i2c-1", .functionality = I2C_FUNC_SMBUS_BYTE_DATA | I2C_FUNC_SMBUS_I2C_BLOCK});
  const LinuxI2cBusOpened opened = open_linux_i2c_bus("/dev/i2c-1", {}, adapter.table());
  std::printf("  refused: %s\n", opened.message.c_str());
  EXPECT_FALSE(opened.bus);
  EXPECT_NE(opened.message.find("/dev/i2c-1"), std::string::npos);
  EXPECT_NE(opened.message.find("I2C_FUNC_I2C"), std::string::npos);
  EXPECT_EQ(adapter.close_calls(), 1);  // the descriptor is not leaked
  EXPECT_FALSE(adapter.is_open());
}

TEST(I2cLinuxBus, MissingNodeThroughTheSeamNamesPathAndHint) {
  RegisterFile device;
  DeviceSyscalls adapter(device, kImuAddress);  // only /dev/i2c-1 exists
  const LinuxI2cBusOpened opened = open_linux_i2c_bus("/dev/i2c-3", {}, adapter.table());
  EXPECT_FALSE(opened.bus);
  EXPECT_EQ(opened.message, "cannot open /dev/i2c-3: No such file or directory (is i2c-dev loaded / dtparam=i2c_arm=on?)");
}

TEST(I2cLinuxBus, MissingNodeOnThisMachine) {
  struct stat st {};
  if (::stat("/dev/i2c-7", &st) == 0) GTEST_SKIP() << "/dev/i2c-7 exists here";
  const LinuxI2cBusOpened opened = open_linux_i2c_bus("/dev/i2c-7");
  std::printf("  %s\n", opened.message.c_str());
  EXPECT_FALSE(opened.bus);
  EXPECT_EQ(opened.message, "cannot open /dev/i2c-7: No such file or directory (is i2c-dev loaded / dtparam=i2c_arm=on?)");
}

TEST(I2cLinuxBus, NegativeRetriesRefused) {
  RegisterFile device;
  DeviceSyscalls adapter(device, kImuAddress);
  const LinuxI2cBusOpened opened = open_linux_i2c_bus("/dev/i2c-1", {.max_retries = -1}, adapter.table());
  EXPECT_FALSE(opened.bus);
  EXPECT_EQ(adapter.open_calls(), 0);
}

TEST(I2cLinuxBus, RegisterReadIsOneCombinedTransferOfTwoMessages) {
  Rig rig;
  std::uint8_t value = 0;
  const I2cStatus st = rig.who_am_i(value);
  ASSERT_TRUE(st) << st.message;
  EXPECT_EQ(value, kWhoAmIValue);
  ASSERT_EQ(rig.adapter.rdwr_calls(), 1);
  ASSERT_EQ(rig.adapter.transfers().size(), 1u);
  const std::vector<DeviceSyscalls::Message>& m = rig.adapter.transfers()[0];
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].address, kImuAddress);
  EXPECT_EQ(m[0].flags, 0);
  EXPECT_EQ(m[0].length, 1);
  EXPECT_EQ(m[0].data, std::vector<std::uint8_t>{kWhoAmIRegister});
  EXPECT_EQ(m[1].address, kImuAddress);
  EXPECT_EQ(m[1].flags, I2C_M_RD);
  EXPECT_EQ(m[1].length, 1);
  EXPECT_EQ(rig.device.writes, 1);
  EXPECT_EQ(rig.device.reads, 1);
  EXPECT_TRUE(rig.adapter.violations().empty());
  EXPECT_EQ(rig.bus->counters().transfers, 1u);
  EXPECT_EQ(rig.bus->counters().retries, 0u);
  EXPECT_EQ(rig.bus->counters().failed(), 0u);
}

TEST(I2cLinuxBus, BurstReadAutoIncrements) {
  Rig rig;
  const std::uint8_t reg = kAccelXoutH;
  std::array<std::uint8_t, 12> data{};
  ASSERT_TRUE(rig.bus->write_read(kImuAddress, {&reg, 1}, data));
  for (int i = 0; i < 12; ++i) EXPECT_EQ(data[i], 0x10 + i) << i;
  ASSERT_EQ(rig.adapter.transfers().size(), 1u);
  EXPECT_EQ(rig.adapter.transfers()[0][1].length, 12);
}

TEST(I2cLinuxBus, WriteIsOneMessage) {
  Rig rig;
  const std::array<std::uint8_t, 3> out{kPwrMgmt1, 0x01, 0x00};  // PWR_MGMT_1 = CLKSEL 1, PWR_MGMT_2 = 0
  ASSERT_TRUE(rig.bus->write(kImuAddress, out));
  ASSERT_EQ(rig.adapter.transfers().size(), 1u);
  const std::vector<DeviceSyscalls::Message>& m = rig.adapter.transfers()[0];
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].flags, 0);
  EXPECT_EQ(m[0].length, 3);
  EXPECT_EQ(m[0].data, std::vector<std::uint8_t>(out.begin(), out.end()));
  EXPECT_EQ(rig.device.regs[kPwrMgmt1], 0x01);
  EXPECT_EQ(rig.device.regs[kPwrMgmt1 + 1], 0x00);
  EXPECT_EQ(rig.device.reads, 0);
}

TEST(I2cLinuxBus, NoAckIsReportedAtOnceNeverRetried) {
  for (const int e : {ENXIO, EREMOTEIO}) {
    Rig rig;
    rig.adapter.inject_errno(e);
    std::uint8_t value = 0;
    const I2cStatus st = rig.who_am_i(value);
    std::printf("  %s: %s\n", strerrorname_np(e), st.message.c_str());
    EXPECT_EQ(st.error, I2cError::no_ack);
    EXPECT_NE(st.message.find(std::strerror(e)), std::string::npos);
    EXPECT_NE(st.message.find("0x68"), std::string::npos);
    EXPECT_EQ(rig.adapter.rdwr_calls(), 1);
    EXPECT_EQ(rig.bus->counters().retries, 0u);
    EXPECT_EQ(rig.bus->counters().no_ack, 1u);
  }
}

TEST(I2cLinuxBus, AbsentAddressIsNoAck) {
  Rig rig;
  std::uint8_t value = 0;
  const I2cStatus st = rig.who_am_i(value, 0x69);  // AD0 high: nobody there
  EXPECT_EQ(st.error, I2cError::no_ack);
  EXPECT_EQ(rig.adapter.rdwr_calls(), 1);
  EXPECT_EQ(rig.device.writes, 0);
}

TEST(I2cLinuxBus, DeviceNackBecomesNoAck) {
  Rig rig;
  rig.device.nack = true;
  std::uint8_t value = 0;
  EXPECT_EQ(rig.who_am_i(value).error, I2cError::no_ack);
  EXPECT_EQ(rig.adapter.rdwr_calls(), 1);
}

TEST(I2cLinuxBus, TransientFaultThenSuccessIsRetried) {
  for (const int e : {ETIMEDOUT, EIO, EAGAIN, EPROTO, EBUSY}) {
    Rig rig;
    rig.adapter.inject_errno(e);
    std::uint8_t value = 0;
    const I2cStatus st = rig.who_am_i(value);
    EXPECT_TRUE(st) << strerrorname_np(e) << ": " << st.message;
    EXPECT_EQ(value, kWhoAmIValue) << strerrorname_np(e);
    EXPECT_EQ(rig.adapter.rdwr_calls(), 2) << strerrorname_np(e);
    EXPECT_EQ(rig.bus->counters().retries, 1u);
    EXPECT_EQ(rig.bus->counters().failed(), 0u);
  }
}

TEST(I2cLinuxBus, RetriesAreBounded) {
  Rig rig;  // max_retries 2: three attempts
  for (int i = 0; i < 3; ++i) rig.adapter.inject_errno(EIO);
  std::uint8_t value = 0;
  const I2cStatus st = rig.who_am_i(value);
  std::printf("  %s\n", st.message.c_str());
  EXPECT_EQ(st.error, I2cError::bus_error);
  EXPECT_NE(st.message.find("Input/output error"), std::string::npos);
  EXPECT_NE(st.message.find("3 attempts"), std::string::npos);
  EXPECT_EQ(rig.adapter.rdwr_calls(), 3);
  EXPECT_EQ(rig.bus->counters().retries, 2u);
  EXPECT_EQ(rig.bus->counters().bus_error, 1u);
  // The fault is gone: the next transfer goes through on its first attempt.
  EXPECT_TRUE(rig.who_am_i(value));
  EXPECT_EQ(rig.adapter.rdwr_calls(), 4);
  EXPECT_EQ(rig.bus->counters().transfers, 2u);
}

TEST(I2cLinuxBus, TimeoutsExhaustRetriesToo) {
  Rig rig({.max_retries = 1});
  rig.adapter.inject_errno(ETIMEDOUT);
  rig.adapter.inject_errno(ETIMEDOUT);
  std::uint8_t value = 0;
  EXPECT_EQ(rig.who_am_i(value).error, I2cError::timeout);
  EXPECT_EQ(rig.adapter.rdwr_calls(), 2);
  EXPECT_EQ(rig.bus->counters().timeout, 1u);
}

TEST(I2cLinuxBus, ZeroRetriesMeansOneAttempt) {
  Rig rig({.max_retries = 0});
  rig.adapter.inject_errno(EIO);
  std::uint8_t value = 0;
  EXPECT_EQ(rig.who_am_i(value).error, I2cError::bus_error);
  EXPECT_EQ(rig.adapter.rdwr_calls(), 1);
  EXPECT_EQ(rig.bus->counters().retries, 0u);
}

TEST(I2cLinuxBus, GoneAdapterIsNotRetried) {
  for (const int e : {ENODEV, EBADF}) {
    Rig rig;
    rig.adapter.inject_errno(e);
    std::uint8_t value = 0;
    const I2cStatus st = rig.who_am_i(value);
    EXPECT_EQ(st.error, I2cError::device_gone);
    EXPECT_NE(st.message.find(std::strerror(e)), std::string::npos);
    EXPECT_EQ(rig.adapter.rdwr_calls(), 1);
    EXPECT_EQ(rig.bus->counters().device_gone, 1u);
  }
}

TEST(I2cLinuxBus, UnsupportedAndInvalidFromTheKernelAreNotRetried) {
  Rig rig;
  rig.adapter.inject_errno(EOPNOTSUPP);
  rig.adapter.inject_errno(EINVAL);
  std::uint8_t value = 0;
  EXPECT_EQ(rig.who_am_i(value).error, I2cError::unsupported);
  EXPECT_EQ(rig.who_am_i(value).error, I2cError::invalid);
  EXPECT_EQ(rig.adapter.rdwr_calls(), 2);
}

TEST(I2cLinuxBus, ReservedAddressesAreRefusedWithoutASyscall) {
  Rig rig;
  std::uint8_t value = 0;
  for (const std::uint8_t a : {0x00, 0x02, 0x78, 0x7F, 0x80, 0xFF}) {
    const I2cStatus st = rig.who_am_i(value, a);
    EXPECT_EQ(st.error, I2cError::invalid) << int{a};
  }
  EXPECT_EQ(rig.adapter.rdwr_calls(), 0);
  EXPECT_EQ(rig.bus->counters().invalid, 6u);
  // The ends of the range reach the adapter (and find nobody there).
  EXPECT_EQ(rig.who_am_i(value, 0x03).error, I2cError::no_ack);
  EXPECT_EQ(rig.who_am_i(value, 0x77).error, I2cError::no_ack);
  EXPECT_EQ(rig.adapter.rdwr_calls(), 2);
}

TEST(I2cLinuxBus, EmptyAndOverlongMessagesAreRefusedWithoutASyscall) {
  Rig rig;
  const std::uint8_t reg = 0;
  std::uint8_t one = 0;
  EXPECT_EQ(rig.bus->write(kImuAddress, {}).error, I2cError::invalid);
  EXPECT_EQ(rig.bus->write_read(kImuAddress, {}, {&one, 1}).error, I2cError::invalid);
  EXPECT_EQ(rig.bus->write_read(kImuAddress, {&reg, 1}, {}).error, I2cError::invalid);
  std::vector<std::uint8_t> big(8193);
  EXPECT_EQ(rig.bus->write_read(kImuAddress, {&reg, 1}, big).error, I2cError::unsupported);
  EXPECT_EQ(rig.bus->write(kImuAddress, big).error, I2cError::unsupported);
  EXPECT_EQ(rig.adapter.rdwr_calls(), 0);
  // 8192 bytes is i2c-dev's limit, not beyond it.
  big.resize(8192);
  EXPECT_TRUE(rig.bus->write_read(kImuAddress, {&reg, 1}, big));
  EXPECT_EQ(big[0], kWhoAmIValue);
  EXPECT_EQ(big[128], kWhoAmIValue);  // the register file's pointer wrapped
  EXPECT_EQ(rig.adapter.rdwr_calls(), 1);
  EXPECT_TRUE(rig.adapter.violations().empty());
  EXPECT_EQ(rig.bus->counters().transfers, 6u);
  EXPECT_EQ(rig.bus->counters().invalid, 3u);
  EXPECT_EQ(rig.bus->counters().unsupported, 2u);
}

// ---- the fake itself catches a malformed request ---------------------------------------

TEST(I2cDeviceSyscalls, RejectsWhatTheBackendMustNotBuild) {
  RegisterFile device;
  DeviceSyscalls adapter(device, kImuAddress);
  const Syscalls sys = adapter.table();
  const int fd = sys.open("/dev/i2c-1", O_RDWR | O_CLOEXEC);
  ASSERT_EQ(fd, adapter.fd());
  std::uint8_t reg = 0;
  std::uint8_t value = 0;
  // A read first, and mismatched addresses: both refused before the device sees them.
  i2c_msg read_first[2] = {{kImuAddress, I2C_M_RD, 1, &value}, {kImuAddress, 0, 1, &reg}};
  i2c_rdwr_ioctl_data d1{read_first, 2};
  EXPECT_EQ(sys.ioctl(fd, I2C_RDWR, &d1), -1);
  EXPECT_EQ(errno, EINVAL);
  i2c_msg two_addresses[2] = {{kImuAddress, 0, 1, &reg}, {0x69, I2C_M_RD, 1, &value}};
  i2c_rdwr_ioctl_data d2{two_addresses, 2};
  EXPECT_EQ(sys.ioctl(fd, I2C_RDWR, &d2), -1);
  i2c_msg ten_bit[1] = {{kImuAddress, I2C_M_TEN, 1, &reg}};
  i2c_rdwr_ioctl_data d3{ten_bit, 1};
  EXPECT_EQ(sys.ioctl(fd, I2C_RDWR, &d3), -1);
  EXPECT_EQ(adapter.violations().size(), 3u);
  EXPECT_EQ(device.writes + device.reads, 0);
  // A well-formed one goes through and returns the message count, like i2c_transfer().
  i2c_msg good[2] = {{kImuAddress, 0, 1, &reg}, {kImuAddress, I2C_M_RD, 1, &value}};
  i2c_rdwr_ioctl_data d4{good, 2};
  EXPECT_EQ(sys.ioctl(fd, I2C_RDWR, &d4), 2);
  EXPECT_EQ(value, kWhoAmIValue);
  EXPECT_EQ(sys.close(fd), 0);
}

// ---- the simulated bus -----------------------------------------------------------------

I2cStatus sim_who_am_i(SimulatedBus& bus, std::uint8_t& value, std::uint8_t address = kImuAddress) {
  const std::uint8_t reg = kWhoAmIRegister;
  return bus.write_read(address, {&reg, 1}, {&value, 1});
}

TEST(I2cSimulatedBus, NoDeviceIsNoAck) {
  SimulatedBus bus;
  std::uint8_t value = 0;
  const I2cStatus st = sim_who_am_i(bus, value);
  EXPECT_EQ(st.error, I2cError::no_ack);
  EXPECT_EQ(st.message, "no device at 0x68");
  EXPECT_EQ(bus.name(), "simulated");
}

TEST(I2cSimulatedBus, RoutesToTheAttachedDeviceUntilDetached) {
  SimulatedBus bus;
  RegisterFile device;
  ASSERT_TRUE(bus.attach(kImuAddress, device));
  std::uint8_t value = 0;
  ASSERT_TRUE(sim_who_am_i(bus, value));
  EXPECT_EQ(value, kWhoAmIValue);
  EXPECT_EQ(sim_who_am_i(bus, value, 0x69).error, I2cError::no_ack);
  bus.detach(kImuAddress);
  EXPECT_EQ(sim_who_am_i(bus, value).error, I2cError::no_ack);
  EXPECT_EQ(device.writes, 1);
}

TEST(I2cSimulatedBus, AttachRefusesReservedAndTakenAddresses) {
  SimulatedBus bus;
  RegisterFile a;
  RegisterFile b;
  EXPECT_EQ(bus.attach(0x02, a).error, I2cError::invalid);
  EXPECT_EQ(bus.attach(0x78, a).error, I2cError::invalid);
  EXPECT_TRUE(bus.attach(kImuAddress, a));
  EXPECT_EQ(bus.attach(kImuAddress, b).error, I2cError::invalid);
  EXPECT_TRUE(bus.attach(0x69, b));  // two IMUs, AD0 low and high
  std::uint8_t value = 0;
  b.regs[kWhoAmIRegister] = 0x42;
  ASSERT_TRUE(sim_who_am_i(bus, value, 0x69));
  EXPECT_EQ(value, 0x42);
}

TEST(I2cSimulatedBus, FailNextFailsExactlyThatManyBeforeTheDevice) {
  for (const I2cError e : {I2cError::no_ack, I2cError::timeout, I2cError::bus_error}) {
    SimulatedBus bus;
    RegisterFile device;
    ASSERT_TRUE(bus.attach(kImuAddress, device));
    bus.fail_next(2, e);
    const std::array<std::uint8_t, 2> out{kPwrMgmt1, 0x01};
    EXPECT_EQ(bus.write(kImuAddress, out).error, e);
    EXPECT_EQ(bus.write(kImuAddress, out).error, e);
    EXPECT_EQ(device.writes, 0);
    EXPECT_EQ(device.regs[kPwrMgmt1], 0x00);
    EXPECT_TRUE(bus.write(kImuAddress, out));
    EXPECT_EQ(device.regs[kPwrMgmt1], 0x01);
    const I2cCounters& c = bus.counters();
    EXPECT_EQ(c.transfers, 3u);
    EXPECT_EQ(c.no_ack + c.timeout + c.bus_error, 2u);
    EXPECT_EQ(e == I2cError::timeout ? c.timeout : e == I2cError::no_ack ? c.no_ack : c.bus_error, 2u);
  }
}

TEST(I2cSimulatedBus, StuckBusTimesOutUntilReleased) {
  SimulatedBus bus;
  RegisterFile device;
  ASSERT_TRUE(bus.attach(kImuAddress, device));
  bus.stick_bus();
  EXPECT_TRUE(bus.is_stuck());
  std::uint8_t value = 0;
  for (int i = 0; i < 5; ++i) EXPECT_EQ(sim_who_am_i(bus, value).error, I2cError::timeout);
  EXPECT_EQ(sim_who_am_i(bus, value, 0x50).error, I2cError::timeout);  // every address: the bus itself
  EXPECT_EQ(device.writes, 0);
  bus.release_bus();
  EXPECT_TRUE(sim_who_am_i(bus, value));
  EXPECT_EQ(value, kWhoAmIValue);
  EXPECT_EQ(bus.counters().timeout, 6u);
  EXPECT_EQ(bus.counters().transfers, 7u);
}

TEST(I2cSimulatedBus, CountsPayloadBytesOfSuccessfulTransfers) {
  SimulatedBus bus;
  RegisterFile device;
  ASSERT_TRUE(bus.attach(kImuAddress, device));
  const std::array<std::uint8_t, 3> out{kPwrMgmt1, 0x01, 0x00};
  ASSERT_TRUE(bus.write(kImuAddress, out));
  const std::uint8_t reg = kAccelXoutH;
  std::array<std::uint8_t, 6> accel{};
  ASSERT_TRUE(bus.write_read(kImuAddress, {&reg, 1}, accel));
  EXPECT_EQ(accel[5], 0x15);
  std::uint8_t value = 0;
  EXPECT_EQ(sim_who_am_i(bus, value, 0x50).error, I2cError::no_ack);  // not counted as bytes
  EXPECT_EQ(bus.counters().bytes_written, 4u);
  EXPECT_EQ(bus.counters().bytes_read, 6u);
  EXPECT_EQ(bus.counters().transfers, 3u);
  EXPECT_EQ(bus.counters().no_ack, 1u);
}

TEST(I2cSimulatedBus, RefusesEmptyTransfersAndReservedAddresses) {
  SimulatedBus bus;
  RegisterFile device;
  ASSERT_TRUE(bus.attach(kImuAddress, device));
  std::uint8_t value = 0;
  const std::uint8_t reg = 0;
  EXPECT_EQ(bus.write(kImuAddress, {}).error, I2cError::invalid);
  EXPECT_EQ(bus.write_read(kImuAddress, {&reg, 1}, {}).error, I2cError::invalid);
  EXPECT_EQ(sim_who_am_i(bus, value, 0x7F).error, I2cError::invalid);
  EXPECT_EQ(device.writes, 0);
  EXPECT_EQ(bus.counters().invalid, 3u);
}

}  // namespace
}  // namespace physiod::drivers::i2c
