// A real Listener on 127.0.0.1:0 on its own io_context thread, for the api tests that go
// through sockets (http_server_test, watch_session_test, backend_executor_test): the
// backend and the options are the test's; the watch hub, the access policy (token
// kToken, open_read as given) and the log lines are kept here.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "api/listener.h"
#include "api/static_files.h"
#include "api/watch_hub.h"

namespace physiod::api::test_support {

inline constexpr const char* kToken = "loopback-server-test-token-0123";

class LoopbackServer {
 public:
  LoopbackServer(Backend& backend, const std::filesystem::path& web, ServerOptions options, bool open_read = true)
      : files_(web), access_{kToken, open_read}, ctx_{backend, files_, &hub_, &access_}, options_(std::move(options)) {
    options_.log = [this](int priority, std::string_view m) {
      std::lock_guard lock(mutex_);
      lines_.push_back("<" + std::to_string(priority) + ">" + std::string(m));
    };
    listener_ = std::make_shared<Listener>(
        ioc_, bind_acceptor(ioc_, boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0)),
        nullptr, ctx_, options_);
    listener_->start();
    thread_ = std::thread([this] { ioc_.run(); });
  }
  ~LoopbackServer() {
    ioc_.stop();
    thread_.join();
  }
  LoopbackServer(const LoopbackServer&) = delete;
  LoopbackServer& operator=(const LoopbackServer&) = delete;

  int port() const { return listener_->local_endpoint().port(); }
  WatchHub& hub() { return hub_; }
  const ServerOptions& options() const { return options_; }
  // Every line logged so far, "<PRIORITY>MESSAGE".
  std::vector<std::string> lines() {
    std::lock_guard lock(mutex_);
    return lines_;
  }
  bool logged(const std::string& needle) {
    for (const std::string& l : lines())
      if (l.find(needle) != std::string::npos) return true;
    return false;
  }

 private:
  StaticFiles files_;
  WatchHub hub_{R"({"class":"version"})"};
  AccessPolicy access_;
  RouteContext ctx_;
  ServerOptions options_;
  boost::asio::io_context ioc_;
  std::shared_ptr<Listener> listener_;
  std::thread thread_;
  std::mutex mutex_;
  std::vector<std::string> lines_;
};

}  // namespace physiod::api::test_support
