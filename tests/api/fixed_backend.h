// A Backend for the router's tests (router_test.cpp, openapi_test.cpp): fixed health, and
// athletes and sessions kept in memory with the daemon's rules, so that every route's
// statuses can be produced: one session running at a time; a stop is stored with a lag, as
// the daemon's store records it within a commit interval (until the session is next read,
// here), during which the session is "stopping" and refuses markers and deletion with 409;
// a finished session's marker needs its time; an athlete with sessions is deleted only
// with cascade, never while one of theirs is live; and the store can be made unavailable.
#pragma once

#include <algorithm>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "api/backend.h"

namespace physiod::api {

class FixedBackend final : public Backend {
 public:
  // Called first by sessions(): a test holds the backend there (backend_executor_test.cpp).
  std::function<void()> hold;

  HealthReport health() const override {
    HealthReport h;
    h.version = "9.9.9";
    h.uptime_s = 12.5;
    h.database = {"/tmp/x.db", "open", 1, "wal", true, "ok"};
    h.devices = {{"imu", "simulated", "streaming", ""}, {"gas", "hardware", "reconnecting", "EIO"}};
    return h;
  }
  SessionReply start_session(const SessionStart& r) override {
    check();
    if (running_) return {Outcome::conflict, "session " + std::to_string(*running_) + " is running", {}};
    std::int64_t athlete_id = 0;
    if (r.athlete_id) {
      if (!athletes_.count(*r.athlete_id)) return {Outcome::unprocessable, "no athlete " + std::to_string(*r.athlete_id), {}};
      athlete_id = *r.athlete_id;
    } else {
      athlete_id = create_athlete(*r.athlete).athlete->id;
    }
    SessionView v;
    v.id = ++last_session_;
    v.state = "running";
    v.athlete_id = athlete_id;
    v.athlete = athletes_[athlete_id].fields.name;
    v.age_years = athletes_[athlete_id].fields.age_years;
    athletes_[athlete_id].sessions.push_back(v.id);
    sessions_[v.id] = v;
    running_ = v.id;
    return {Outcome::created, "", v};
  }
  SessionReply stop_session(std::int64_t id) override {
    check();
    if (!sessions_.count(id)) return {Outcome::not_found, "no session " + std::to_string(id), {}};
    if (running_ != id) return {Outcome::conflict, "session " + std::to_string(id) + " is not running", {}};
    running_.reset();
    stopping_ = id;
    sessions_[id].state = "stopped";
    return {Outcome::ok, "", sessions_[id]};
  }
  SessionReply session(std::int64_t id) const override {
    check();
    if (stopping_ == id) stopping_.reset();  // the store has caught up
    if (!sessions_.count(id)) return {Outcome::not_found, "no session " + std::to_string(id), {}};
    return {Outcome::ok, "", sessions_.at(id)};
  }
  SessionPage sessions(const SessionQuery& q) const override {
    if (hold) hold();
    check();
    SessionPage page;
    for (auto it = sessions_.rbegin(); it != sessions_.rend(); ++it)
      if (!q.before || it->first < *q.before) page.sessions.push_back(it->second);
    return page;
  }
  SessionReply delete_session(std::int64_t id) override {
    check();
    if (!sessions_.count(id)) return {Outcome::not_found, "no session " + std::to_string(id), {}};
    if (live(id)) return {Outcome::conflict, "session " + std::to_string(id) + " is live", {}};
    auto& of = athletes_[*sessions_[id].athlete_id].sessions;
    of.erase(std::remove(of.begin(), of.end(), id), of.end());
    sessions_.erase(id);
    return {Outcome::deleted, "", {}};
  }
  MarkerReply add_marker(std::int64_t id, const MarkerRequest& r) override {
    check();
    if (!sessions_.count(id)) return {Outcome::not_found, "no session " + std::to_string(id), {}};
    if (stopping_ == id) return {Outcome::conflict, "session " + std::to_string(id) + " is stopping", {}};
    if (running_ != id && !r.t_s) return {Outcome::unprocessable, "a finished session's marker needs t_s", {}};
    return {Outcome::created, "", MarkerView{id, r.t_s.value_or(0.0), r.text}};
  }
  ExportReply export_session(std::int64_t id, SessionExport what) const override {
    check();
    if (!sessions_.count(id)) return {Outcome::not_found, "no session " + std::to_string(id), "", "", "", {}};
    if (what == SessionExport::session_csv && live(id))
      return {Outcome::conflict, "its grid is stored at its end", "", "", "", {}};
    if ((what == SessionExport::vo2_model || what == SessionExport::vco2_model) && live(id))
      return {Outcome::not_found, "no live model yet", "", "", "", {}};
    const bool csv = what == SessionExport::breaths_csv || what == SessionExport::session_csv;
    return {Outcome::ok, "", csv ? "text/csv" : "application/json", csv ? "breaths.csv" : "events.json",
            csv ? "t\n" : "{\"events\":[]}", sessions_.at(id).state};
  }
  // Two pieces after the header, for a known session.
  StreamedExport export_imu(std::int64_t id, ImuFormat format) const override {
    check();
    StreamedExport e;
    if (!sessions_.count(id)) return {Outcome::not_found, "no session " + std::to_string(id), "", "", {}, {}};
    e.content_type = format == ImuFormat::csv ? "text/csv" : "application/x-ndjson";
    e.filename = "imu";
    e.session_state = sessions_.at(id).state;
    e.next = [n = 0]() mutable -> std::optional<std::string> {
      if (n == 3) return std::nullopt;
      return std::string(n++ == 0 ? "t_s\n" : "1\n");
    };
    return e;
  }
  std::vector<AthleteView> athletes() const override {
    check();
    std::vector<AthleteView> out;
    for (const auto& [id, a] : athletes_) out.push_back(a);
    return out;
  }
  AthleteReply create_athlete(const AthleteFields& f) override {
    check();
    AthleteView a;
    a.id = ++last_athlete_;
    a.fields = f;
    athletes_[a.id] = a;
    return {Outcome::created, "", a};
  }
  AthleteReply athlete(std::int64_t id) const override {
    check();
    if (!athletes_.count(id)) return {Outcome::not_found, "no athlete " + std::to_string(id), {}};
    return {Outcome::ok, "", athletes_.at(id)};
  }
  AthleteReply update_athlete(std::int64_t id, const AthleteFields& f) override {
    check();
    if (!athletes_.count(id)) return {Outcome::not_found, "no athlete " + std::to_string(id), {}};
    athletes_[id].fields = f;
    return {Outcome::ok, "", athletes_[id]};
  }
  AthleteReply delete_athlete(std::int64_t id, bool cascade) override {
    check();
    if (!athletes_.count(id)) return {Outcome::not_found, "no athlete " + std::to_string(id), {}};
    const std::vector<std::int64_t> of = athletes_[id].sessions;
    if (!of.empty() && !cascade) return {Outcome::conflict, "the athlete has sessions", {}};
    for (std::int64_t s : of)
      if (live(s)) return {Outcome::conflict, "session " + std::to_string(s) + " is live", {}};
    for (std::int64_t s : of) sessions_.erase(s);
    athletes_.erase(id);
    return {Outcome::deleted, "", {}};
  }
  ExportReply export_athlete(std::int64_t id) const override {
    check();
    if (!athletes_.count(id)) return {Outcome::not_found, "no athlete " + std::to_string(id), "", "", "", {}};
    return {Outcome::ok, "", "application/json", "athlete-" + std::to_string(id) + ".json", "{}", {}};
  }

  // Calibrations: one procedure at a time, none during a session; finish stores one
  // calibration; an import is stored when it names a sensor; one whose quality was not
  // accepted cannot be made active; the simulated IMU answers only when `simulated`.
  ProcedureReply start_calibration(const ProcedureRequest&) override {
    check();
    if (running_) return {Outcome::conflict, "session " + std::to_string(*running_) + " is running", {}};
    if (procedure_ && procedure_->run == ProcedureRun::running) return {Outcome::conflict, "a calibration is running", {}};
    procedure_ = ProcedureStatus{};
    procedure_->progress.total = 12;
    procedure_->progress.pose = 0;
    return {Outcome::created, "", procedure_};
  }
  ProcedureReply calibration_procedure() const override {
    check();
    if (!procedure_) return {Outcome::not_found, "no calibration has run", {}};
    return {Outcome::ok, "", procedure_};
  }
  ProcedureReply command_calibration(ProcedureCommand c, std::optional<int> pose) override {
    check();
    if (!procedure_ || procedure_->run != ProcedureRun::running) return {Outcome::conflict, "no calibration is running", {}};
    if (c == ProcedureCommand::retry && (!pose || *pose > procedure_->progress.total))
      return {Outcome::unprocessable, "pose must be from 1 to 12", {}};
    if (c == ProcedureCommand::cancel) procedure_->run = ProcedureRun::cancelled;
    if (c == ProcedureCommand::finish) {
      procedure_->run = ProcedureRun::stored;
      procedure_->stored.push_back(*import_calibration(R"({"sensor":"accel","quality":{"accepted":true}})").calibration);
    }
    return {Outcome::ok, "", procedure_};
  }
  std::vector<CalibrationView> calibrations() const override {
    check();
    std::vector<CalibrationView> out;
    for (const auto& [id, c] : calibrations_) out.insert(out.begin(), c);
    return out;
  }
  CalibrationReply calibration(std::int64_t id) const override {
    check();
    if (!calibrations_.count(id)) return {Outcome::not_found, "no calibration " + std::to_string(id), {}};
    return {Outcome::ok, "", calibrations_.at(id)};
  }
  CalibrationReply activate_calibration(std::int64_t id) override {
    check();
    if (!calibrations_.count(id)) return {Outcome::not_found, "no calibration " + std::to_string(id), {}};
    if (running_) return {Outcome::conflict, "session " + std::to_string(*running_) + " is running", {}};
    if (calibrations_[id].json.find(R"("accepted":false)") != std::string::npos)
      return {Outcome::unprocessable, "calibration " + std::to_string(id) + " failed its acceptance check", {}};
    calibrations_[id].active = true;
    return {Outcome::ok, "", calibrations_[id]};
  }
  CalibrationReply import_calibration(const std::string& json) override {
    check();
    if (json.find(R"("sensor")") == std::string::npos) return {Outcome::unprocessable, "not a calibration", {}};
    const std::int64_t id = ++last_calibration_;
    calibrations_[id] = CalibrationView{id, "2026-12-18T12:00:00Z", false, json};
    return {Outcome::created, "", calibrations_[id]};
  }
  SimulationReply hold_simulated_imu(const std::optional<SimulatedPose>&) override {
    if (!simulated) return {Outcome::not_found, "the IMU is not simulated"};
    return {Outcome::ok, "held"};
  }
  bool simulated = false;
  // A re-fit of a finished session; order 999 stands for another re-fit running (429),
  // an order above 1000 for one the grid cannot hold (422).
  ExportReply refit_model(std::int64_t id, const RefitRequest& r) const override {
    check();
    if (!sessions_.count(id)) return {Outcome::not_found, "no session " + std::to_string(id), "", "", "", {}};
    if (live(id)) return {Outcome::conflict, "session " + std::to_string(id) + " is running", "", "", "", {}};
    if (r.order == 999) return {Outcome::too_many_requests, "a re-fit is running", "", "", "", {}};
    if (r.order && *r.order > 1000) return {Outcome::unprocessable, "the fit failed", "", "", "", {}};
    return {Outcome::ok, "", "application/json", "model.json", "{}", "stopped"};
  }

 // While set, every call but health throws Unavailable, as the daemon's backend does
  // when the store cannot answer (the router's 503).
  bool unavailable = false;

 private:
  void check() const {
    if (unavailable) throw Unavailable("the database is locked by another process");
  }
  bool live(std::int64_t id) const { return running_ == id || stopping_ == id; }

  std::map<std::int64_t, AthleteView> athletes_;
  std::map<std::int64_t, SessionView> sessions_;
  std::optional<std::int64_t> running_;
  mutable std::optional<std::int64_t> stopping_;
  std::int64_t last_session_ = 0, last_athlete_ = 0, last_calibration_ = 0;
  std::optional<ProcedureStatus> procedure_;
  std::map<std::int64_t, CalibrationView> calibrations_;
};

}  // namespace physiod::api
