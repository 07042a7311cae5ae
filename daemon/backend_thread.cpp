// The REST routes' thread (see backend_thread.h).
#include "daemon/backend_thread.h"

#include <exception>
#include <string>

namespace physiod::daemon {

BackendThread::BackendThread(Logger& log, api::FaultCounters& faults, int threads) : work_(ioc_.get_executor()) {
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this, &log, &faults] {
    // The HTTP sessions catch what their jobs throw (http_session.h); this is the last
    // guard, as the event loop's in daemon.cpp: a job's exception is logged and counted,
    // and the thread goes on with the next.
    for (;;) {
      try {
        ioc_.run();
        return;
      } catch (const std::exception& e) {
        faults.count(faults.event_loop_exceptions);
        log.error(std::string("physiod: backend thread: internal error: ") + e.what() + "; serving on");
      } catch (...) {
        faults.count(faults.event_loop_exceptions);
        log.error("physiod: backend thread: internal error: an exception that is not a std::exception; serving on");
      }
    }
  });
}

BackendThread::~BackendThread() {
  work_.reset();  // run() returns once the jobs handed over are done
  for (std::thread& t : threads_) t.join();
}

}  // namespace physiod::daemon
