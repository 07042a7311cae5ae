// daemon/device_thread.h: a device thread's body that throws is restarted after the
// backoff, each exception counted and logged as one error line naming the device.
#include "daemon/device_thread.h"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <thread>

namespace physiod::daemon {
namespace {

TEST(DeviceThread, AThrowingBodyIsCountedLoggedAndRestarted) {
  std::ostringstream out;
  Logger log(out, LogLevel::info);
  api::FaultCounters faults;
  int starts = 0;
  std::jthread t([&](std::stop_token stop) {
    run_device_thread(stop, "gas", log, faults, [&](std::stop_token) {
      ++starts;
      if (starts == 1) throw std::runtime_error("framer bug on line\n42");
      if (starts == 2) throw 7;  // not a std::exception
    });
  });
  t.join();  // the third start returns: the thread ends
  EXPECT_EQ(starts, 3);
  EXPECT_EQ(api::snapshot(faults).device_thread_exceptions, 2u);
  const std::string text = out.str();
  EXPECT_NE(text.find("<3>physiod: gas thread: internal error: framer bug on line\\x0a42; restarting it in 500 ms\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("not a std::exception; restarting it in 1000 ms"), std::string::npos) << text;
}

TEST(DeviceThread, AStopDuringTheBackoffEndsIt) {
  std::ostringstream out;
  Logger log(out, LogLevel::info);
  api::FaultCounters faults;
  int starts = 0;
  std::jthread t([&](std::stop_token stop) {
    run_device_thread(stop, "imu", log, faults, [&](std::stop_token) {
      ++starts;
      throw std::runtime_error("always");
    });
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  t.request_stop();
  t.join();
  EXPECT_EQ(starts, 1) << "stopped in its first backoff, not started again";
}

}  // namespace
}  // namespace physiod::daemon
