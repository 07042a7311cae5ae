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

#include "api/listener.h"
#include "api/static_files.h"
#include "api/watch_hub.h"
#include "tests/api/fixed_backend.h"
#include "tests/support/raw_http.h"
#include "tests/support/temp_dir.h"
#include "tests/support/watch_client.h"

namespace physiod::api {
namespace {

using namespace std::chrono_literals;
constexpr const char* kToken = "backend-executor-test-token-0123";

class Server {
 public:
  explicit Server(bool backend_executor) : files_(dir_.path()) {
    if (backend_executor) {
      options_.backend = backend_ioc_.get_executor();
      backend_thread_ = std::thread([this] { backend_ioc_.run(); });
    }
    listener_ = std::make_shared<Listener>(
        ioc_, bind_acceptor(ioc_, boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0)),
        nullptr, ctx_, options_);
    listener_->start();
    thread_ = std::thread([this] { ioc_.run(); });
  }
  ~Server() {
    ioc_.stop();
    thread_.join();
    work_.reset();
    backend_ioc_.stop();
    if (backend_thread_.joinable()) backend_thread_.join();
  }
  int port() const { return listener_->local_endpoint().port(); }
  WatchHub& hub() { return hub_; }
  FixedBackend& backend() { return backend_; }

 private:
  test::TempDir dir_;
  FixedBackend backend_;
  StaticFiles files_;
  WatchHub hub_{R"({"class":"version"})"};
  AccessPolicy access_{kToken, false};
  RouteContext ctx_{backend_, files_, &hub_, &access_};
  ServerOptions options_;
  boost::asio::io_context ioc_;
  boost::asio::io_context backend_ioc_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_{backend_ioc_.get_executor()};
  std::shared_ptr<Listener> listener_;
  std::thread thread_;
  std::thread backend_thread_;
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
