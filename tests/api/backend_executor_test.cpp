// The routes on their own executor (api::ServerOptions::backend, the daemon's backend
// thread): while a route is held inside the backend (a slow export, a slow disk), the
// event loop still writes the watch's frames, and the held request is answered once the
// backend lets go. The control: without that executor the held backend holds the watch
// too (no frame arrives until it lets go), so the first test can fail.
#include <gtest/gtest.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <chrono>
#include <future>
#include <optional>
#include <thread>

#include "tests/api/fixed_backend.h"
#include "tests/api/loopback_server.h"
#include "tests/support/raw_http.h"
#include "tests/support/temp_dir.h"
#include "tests/support/watch_client.h"

namespace physiod::api {
namespace {

using namespace std::chrono_literals;
using test_support::kToken;

class Server {
 public:
  explicit Server(bool backend_executor) : server_(backend_, dir_.path(), options_with(backend_executor)) {
    if (backend_executor) backend_thread_ = std::thread([this] { backend_ioc_.run(); });
  }
  ~Server() {
    work_.reset();
    backend_ioc_.stop();
    if (backend_thread_.joinable()) backend_thread_.join();
  }
  int port() const { return server_.port(); }
  WatchHub& hub() { return server_.hub(); }
  FixedBackend& backend() { return backend_; }

 private:
  ServerOptions options_with(bool backend_executor) {
    ServerOptions o;
    if (backend_executor) o.backend = backend_ioc_.get_executor();
    return o;
  }
  boost::asio::io_context backend_ioc_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_{backend_ioc_.get_executor()};
  std::thread backend_thread_;
  test::TempDir dir_;
  FixedBackend backend_;
  test_support::LoopbackServer server_;
};

// Holds GET /api/v1/sessions inside the backend, publishes a frame, and returns what the
// watch client got within `wait` while the backend held; then lets go and checks the
// held request's answer.
std::size_t frames_while_held(bool backend_executor, std::chrono::milliseconds wait) {
  Server server(backend_executor);
  test::WatchClient watch(server.port());
  EXPECT_EQ(watch.read(1)[0]["class"], "version");
  std::promise<void> entered, release;
  std::shared_future<void> released = release.get_future().share();
  server.backend().hold = [&entered, released] {
    entered.set_value();
    released.wait();
  };
  std::future<test::RawReply> held = std::async(std::launch::async, [&] {
    return test::raw_exchange(server.port(), test::request_bytes("GET", "/api/v1/sessions", std::string("Bearer ") + kToken),
                              10s);
  });
  entered.get_future().wait();  // the backend is inside sessions() now
  server.hub().publish(WatchClass::breath, R"({"class":"breath","n":1})");
  const std::size_t got = watch.read_until_quiet(wait).size();
  release.set_value();
  EXPECT_EQ(held.get().status, 200) << "the held request is answered once the backend lets go";
  return got;
}

TEST(BackendExecutor, ARouteHeldInTheBackendDoesNotHoldTheWatch) {
  EXPECT_EQ(frames_while_held(true, 3000ms), 1u);
}

TEST(BackendExecutor, WithoutItTheHeldBackendHoldsTheWatch) {
  EXPECT_EQ(frames_while_held(false, 500ms), 0u);
}

}  // namespace
}  // namespace physiod::api
