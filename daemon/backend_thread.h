// The thread the REST routes run on (api::ServerOptions::backend): every call of the
// daemon's Backend (the store's reads, the session and athlete exports, the streamed
// IMU's pieces) runs here, one at a time and in order, so that the event loop's thread
// writes the watch's frames and reads requests while an export reads the database. The
// Backend stays single-threaded as before (it was the event loop's); the event loop only
// parses, hands over and writes. Its io_context runs until the destructor, which lets
// the jobs already handed over finish (a backend call is never cut in the middle: it
// may be writing the store) and joins the thread; destroy it before the database.
#pragma once

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <thread>
#include <vector>

#include "api/fault_counters.h"
#include "daemon/log.h"

namespace physiod::daemon {

class BackendThread {
 public:
  // `threads` run the jobs (more than one: the jobs must be thread-safe, as re-fits are).
  BackendThread(Logger& log, api::FaultCounters& faults, int threads = 1);
  ~BackendThread();
  BackendThread(const BackendThread&) = delete;
  BackendThread& operator=(const BackendThread&) = delete;

  boost::asio::io_context::executor_type executor() { return ioc_.get_executor(); }

 private:
  boost::asio::io_context ioc_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  std::vector<std::thread> threads_;
};

}  // namespace physiod::daemon
