// A Backend for the router's tests (router_test.cpp, openapi_test.cpp): fixed health, and
// one session at a time as the daemon's, so that every session route's statuses can be
// produced.
#pragma once

#include <optional>
#include <string>

#include "api/backend.h"

namespace physiod::api {

class FixedBackend final : public Backend {
 public:
  HealthReport health() const override {
    HealthReport h;
    h.version = "9.9.9";
    h.uptime_s = 12.5;
    h.database = {"/tmp/x.db", "open", 1, "wal", true, "ok"};
    h.devices = {{"imu", "simulated", "streaming", ""}, {"gas", "hardware", "reconnecting", "EIO"}};
    return h;
  }
  // One session at a time, as the daemon: the routes' statuses are tested against it.
  SessionReply start_session(const SessionStart& r) override {
    if (running_) return {SessionOutcome::conflict, "session " + std::to_string(running_->id) + " is running", {}};
    running_ = SessionView{};
    running_->id = ++last_id_;
    running_->state = "running";
    running_->athlete = r.athlete;
    running_->age_years = r.age_years;
    return {SessionOutcome::created, "", running_};
  }
  SessionReply stop_session(std::int64_t id) override {
    if (id > last_id_) return {SessionOutcome::not_found, "no session " + std::to_string(id), {}};
    if (!running_ || running_->id != id) return {SessionOutcome::conflict, "session " + std::to_string(id) + " is not running", {}};
    SessionView v = *running_;
    v.state = "stopped";
    running_.reset();
    return {SessionOutcome::ok, "", v};
  }
  SessionReply session(std::int64_t id) const override {
    if (running_ && running_->id == id) return {SessionOutcome::ok, "", running_};
    return {SessionOutcome::not_found, "no session " + std::to_string(id), {}};
  }
  // The running session, when the query does not leave it out by its cursor.
  SessionPage sessions(const SessionQuery& q) const override {
    SessionPage page;
    if (running_ && (!q.before || running_->id < *q.before)) page.sessions.push_back(*running_);
    return page;
  }

 private:
  std::optional<SessionView> running_;
  std::int64_t last_id_ = 0;
};

}  // namespace physiod::api
