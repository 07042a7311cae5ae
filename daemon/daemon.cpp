// Wiring of the daemon's parts on one Asio event loop.
#include "daemon/daemon.h"

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <filesystem>
#include <functional>

#include "api/json_text.h"
#include "api/listener.h"
#include "api/tls_context.h"
#include "api/static_files.h"
#include "api/watch_hub.h"
#include "api/access.h"
#include "daemon/api_token.h"
#include "daemon/backend_thread.h"
#include "daemon/config.h"
#include "daemon/daemon_backend.h"
#include "daemon/endpoint.h"
#include "daemon/gas_service.h"
#include "daemon/integrity_check.h"
#include "daemon/imu_service.h"
#include "daemon/sd_notify.h"
#include "daemon/socket_activation.h"
#include "daemon/state_folder.h"
#include "daemon/calibration_run.h"
#include "daemon/calibration_service.h"
#include "daemon/simulated_athlete.h"
#include "daemon/simulated_hand.h"
#include "daemon/simulation_truth.h"
#include "daemon/state_paths.h"
#include "daemon/session/cue_sink.h"
#include "daemon/session/fan_out_sink.h"
#include "daemon/session/session_manager.h"
#include "daemon/session/session_pipeline.h"
#include "daemon/session/store_sink.h"
#include "daemon/session/watch_sink.h"
#include "db/database.h"
#include "db/session_store.h"
#include "db/store_writer.h"
#include "drivers/gpio/gpiod_line.h"
#include "drivers/imu/imu_stream.h"
#include "drivers/serial/termios_port.h"
#include "model/text/number_format.h"
#include "physiod_version.h"

namespace physiod::daemon {
namespace fs = std::filesystem;

namespace {

LogLevel level_from(const std::string& name) {
  if (name == "error") return LogLevel::error;
  if (name == "warning") return LogLevel::warning;
  if (name == "debug") return LogLevel::debug;
  return LogLevel::info;
}

ImuServiceOptions imu_options(const Config& c, drivers::MonotonicClock clock) {
  ImuServiceOptions o;
  o.stream.clock = clock;
  o.simulated = c.simulate;
  o.stream.bus = c.imu.i2c_bus;
  if (c.imu.drdy_line >= 0) o.stream.drdy = c.imu.drdy_chip + ":" + std::to_string(c.imu.drdy_line);
  o.stream.driver.address = static_cast<std::uint8_t>(c.imu.i2c_address);
  o.stream.driver.rate_hz = c.imu.rate_hz;
  return o;
}

drivers::gas::GasReaderOptions gas_options(const Config& c, drivers::MonotonicClock clock) {
  drivers::gas::GasReaderOptions o;
  o.clock = clock;
  o.port = {c.gas.port, c.gas.baud};
  o.protocol = c.gas.protocol;
  o.protocol_options.column_map = c.gas.columns;
  return o;
}

// --simulate: the virtual athlete breathing the simulated athlete's effort (closed loop:
// simulated_athlete.h), a 30-year-old, 70-kg, moderately fit one (VO2max 38 ml/kg/min,
// HR at rest 70 bpm), so that a continued climb takes HR over the protocol's 80 % of HRmax
// (to ~87 %) and descending or standing brings it under 60 %.
SimulatedAnalyserOptions simulated_gas(std::shared_ptr<SimulatedAthlete> athlete, drivers::MonotonicClock clock,
                                       SimulationTruth* truth) {
  SimulatedAnalyserOptions o;
  o.clock = clock;
  if (truth) o.on_sent = [truth](std::int64_t ns, const signal::BreathRecord& b) { truth->breath(ns, b); };
  o.athlete.vo2max_ml_kg_min = 38.0;
  o.athlete.hr_rest_bpm = 70.0;
  o.follow = std::move(athlete);
  return o;
}

}  // namespace

int run_daemon(const CommandLine& args, Logger& log) {
  ConfigResult loaded = args.config_path ? load_config(*args.config_path) : config_from_json(nlohmann::json::object());
  if (!loaded.config) {
    log.error("physiod: configuration error: " + loaded.error);
    return 2;
  }
  Config config = *loaded.config;
  Config file_config = config;  // as the file says, without the command line's overrides (SIGHUP compares it)
  if (args.database) config.database = *args.database;
  if (args.listen) config.listen = *args.listen;
  if (args.simulate) config.simulate = true;
  log.set_threshold(level_from(config.log_level));
  if (!config.simulate && (args.speed != 1.0 || args.simulate_truth || args.simulate_bus_drop || args.simulate_imu_errors)) {
    log.error(std::string("physiod: ") +
              (args.simulate_truth        ? "--simulate-truth"
               : args.simulate_bus_drop   ? "--simulate-bus-drop"
               : args.simulate_imu_errors ? "--simulate-imu-errors"
                                          : "--speed") +
              " needs the simulated devices (--simulate)");
    return 2;
  }
  // The one clock of every device timestamp and session time (monotonic_clock.h).
  const drivers::MonotonicClock clock =
      args.speed == 1.0 ? drivers::MonotonicClock{} : drivers::MonotonicClock::scaled(args.speed);

  const auto endpoint = parse_endpoint(config.listen);
  if (!endpoint) {
    log.error("physiod: configuration error: key 'listen': '" + config.listen + "' is not HOST:PORT");
    return 2;
  }

  if (!config.simulate && !drivers::serial::is_standard_baud(config.gas.baud)) {
    log.error("physiod: configuration error: key 'gas.baud': " + std::to_string(config.gas.baud) +
              " is not a standard baud rate");
    return 2;
  }
  ImuServiceOptions imu_service_options = imu_options(config, clock);
  if (!imu_service_options.stream.drdy.empty()) {
    if (const auto p = drivers::gpio::parse_gpio_line_spec(imu_service_options.stream.drdy); !p.error.empty()) {
      log.error("physiod: configuration error: key 'imu.drdy_chip': " + p.error);
      return 2;
    }
  }
  // The protocol alone first (a bad name is gas.protocol's fault), then with the column
  // map (a refusal then is gas.columns').
  for (const auto& [key, columns] : {std::pair{"gas.protocol", std::string()}, std::pair{"gas.columns", config.gas.columns}}) {
    if (const drivers::gas::ProtocolCreated p = drivers::gas::make_protocol(config.gas.protocol, {columns}); !p.protocol) {
      log.error(std::string("physiod: configuration error: key '") + key + "': " + p.message);
      return 2;
    }
  }

  const fs::path db_path = database_path(config);
  if (const std::string e = prepare_state_folder(db_path.has_parent_path() ? db_path.parent_path() : fs::path("."));
      !e.empty()) {
    log.error("physiod: " + e);
    return 1;
  }
  // The API token, before anything serves: a token file others may read stops physiod
  // (exit 1, like a database it cannot open) with the command that fixes it.
  const fs::path token_file = token_path_for_database(db_path);
  const ApiToken token = resolve_api_token(config, {token_file, true});
  if (!token.token) {
    log.error("physiod: API token: " + token.message);
    return 1;
  }
  // The token itself is never logged: the journal is readable by more people than the
  // state folder. Where it is, and how to print it, is.
  if (token.origin == TokenOrigin::configuration) {
    log.info("physiod: API token from the configuration key 'api.token'");
    // Allowed (the unit's user must read the file), but worth saying: the token file
    // would have been refused for the same exposure.
    std::error_code perms_error;
    const fs::perms perms =
        args.config_path ? fs::status(*args.config_path, perms_error).permissions() : fs::perms::none;
    if (!perms_error && (perms & fs::perms::others_read) != fs::perms::none)
      log.warning("physiod: " + *args.config_path +
                  " names api.token and every user of this machine may read it: run 'chmod o-r " + *args.config_path +
                  "'");
  } else {
    log.info("physiod: API token " + std::string(token.origin == TokenOrigin::created_file ? "made in " : "in ") +
             token_file.string() + " ('physio token --db " + db_path.string() + "' prints it with the dashboard URL)");
  }
  // Read by the connections on the event loop's thread; the SIGHUP handler, on that same
  // thread, replaces it.
  api::AccessPolicy access{*token.token, config.api.open_read};

  std::optional<db::Database> database;
  try {
    // Checked once serving (IntegrityCheck below), not here: a large file must not delay it.
    database.emplace(db::Database::open(db_path, db::OpenOptions{db::CheckKind::none, db::Synchronous::full, ""}));
  } catch (const db::DbError& e) {
    log.error(std::string("physiod: ") + e.what());
    return 1;
  }
  const db::OpenReport& report = database->report();
  log.info("physiod " + std::string(kVersion) + ": database " + db_path.string() + " schema " +
           std::to_string(report.schema_version) + " (was " + std::to_string(report.found_schema_version) +
           ")");
  // Retention of raw IMU (the bulk of the file: about 20 KB per second of session at
  // 1125 Hz): at start-up, before the writer exists so that no commit waits on the delete,
  // and again on SIGHUP. It goes by the wall clock: a gateway whose clock is years ahead
  // would delete too much, so it is off unless configured (0, the default, keeps everything).
  const auto apply_retention = [&log, &database](int days) {
    if (days <= 0) return;
    try {
      const std::int64_t deleted =
          db::delete_imu_chunks_older_than(*database, std::chrono::days(days), std::chrono::system_clock::now());
      log.info("physiod: retention: " + std::to_string(deleted) + " raw IMU chunk(s) of sessions started more than " +
               std::to_string(days) + " days ago deleted");
    } catch (const db::DbError& e) {
      log.warning(std::string("physiod: retention: ") + e.what());
    }
  };
  apply_retention(config.store.imu_retention_days);

  // The WebSocket watch: before the services that publish to it and the io_context whose
  // sessions hold it, so it outlives them all.
  api::WatchHub watch(api::json_text(nlohmann::ordered_json{
      {"class", "version"}, {"release", kVersion}, {"proto_major", 1}, {"proto_minor", 0}}));
  // What the boundaries catch (connections, the event loop, the device threads), for health.
  const auto faults = std::make_shared<api::FaultCounters>();
  // The session pipeline, before the services that feed it (and after the watch its sink
  // publishes to): the session clock starts here until sessions exist.
  // Its writer has a connection of its own (the daemon's serves the API's reads).
  std::optional<db::StoreWriter> writer;
  try {
    writer.emplace(db_path, db::StoreWriterOptions{});
  } catch (const db::DbError& e) {
    log.error(std::string("physiod: ") + e.what());
    return 1;
  }
  // --simulate: one athlete both simulated devices follow, and who obeys the coach's cues
  // (a real athlete hears the coach).
  std::optional<SimulationTruth> truth;
  if (args.simulate_truth) {
    try {
      truth.emplace(*args.simulate_truth);
    } catch (const std::runtime_error& e) {
      log.error(std::string("physiod: ") + e.what());
      return 1;
    }
  }
  // --simulate: the IMU's sensor errors, and the hand that holds it for a calibration.
  std::shared_ptr<SimulatedHand> hand;
  if (config.simulate) {
    SimulatedSensorErrors errors;
    if (args.simulate_imu_errors) {
      const auto read = read_sensor_errors(*args.simulate_imu_errors);
      if (const std::string* error = std::get_if<std::string>(&read)) {
        log.error("physiod: --simulate-imu-errors " + *args.simulate_imu_errors + ": " + *error);
        return 2;
      }
      errors = std::get<SimulatedSensorErrors>(read);
    }
    hand = std::make_shared<SimulatedHand>(errors);
  }
  std::shared_ptr<SimulatedAthlete> athlete;
  if (config.simulate) {
    SimulatedAthleteOptions o;
    o.clock = clock;
    if (truth) o.on_plan = [t = &*truth](std::int64_t a, std::int64_t b, ExercisePhase p) { t->plan(a, b, p); };
    athlete = std::make_shared<SimulatedAthlete>(o);
  }
  session::WatchSink watch_sink(watch);
  session::StoreSink store_sink(*writer);
  std::optional<session::CueSink> cue_sink;
  std::vector<session::PipelineSink*> sink_list{&watch_sink, &store_sink};
  if (athlete) sink_list.push_back(&cue_sink.emplace(*athlete));
  session::FanOutSink sinks(std::move(sink_list));
  // Published on the pipeline's thread, as the sinks are.
  CalibrationRun calibration_run([&watch_sink](const api::ProcedureStatus& s) { watch_sink.calibration(s); });
  session::SessionPipelineOptions pipeline_options;
  pipeline_options.clock = clock;
  pipeline_options.t0_ns = clock.now_ns();
  pipeline_options.calibration = &calibration_run;
  auto pipeline = std::make_unique<session::SessionPipeline>(pipeline_options, sinks, log, *faults);
  session::SessionManager sessions(*database, pipeline->input(), kVersion, clock,
                                   std::chrono::seconds(config.session.resume_within_s));
  if (sessions.resumed_at_start())
    log.warning("physiod: session " + std::to_string(*sessions.resumed_at_start()) +
                " left running by an unclean stop resumed, " + text::fixed(sessions.resumed_after_s(), 1) +
                " s after its last commit");
  if (sessions.interrupted_at_start() > 0)
    log.warning("physiod: " + std::to_string(sessions.interrupted_at_start()) +
                " session(s) left running by an unclean stop marked interrupted");
  std::string gas_error;
  std::unique_ptr<GasService> gas = GasService::create(
      gas_options(config, clock),
      config.simulate ? std::optional(simulated_gas(athlete, clock, truth ? &*truth : nullptr)) : std::nullopt, log,
      *faults,
      &pipeline->input(), gas_error);
  if (!gas) {  // the configuration was checked above: only the simulator's pty can fail here
    log.error("physiod: gas analyser: " + gas_error);
    return 1;
  }
  imu_service_options.pipeline = &pipeline->input();
  imu_service_options.athlete = athlete;
  imu_service_options.hand = hand;
  // What the calibrations and re-fits it makes say made them (as a session's models do).
  const std::string software = "physiod " + std::string(kVersion);
  CalibrationService calibration(*database, calibration_run, sessions, software);
  const records::ModelRefits refits(db_path, software);
  if (args.simulate_bus_drop)
    imu_service_options.bus_drop = SimulatedBusDrop{args.simulate_bus_drop->first, args.simulate_bus_drop->second};
  auto imu = std::make_unique<ImuService>(std::move(imu_service_options), log, *faults);
  std::optional<IntegrityCheck> integrity;  // started once the socket is open (below)
  DaemonBackend backend(
      *database,
      [&integrity] { return integrity ? integrity->result() : std::string(IntegrityCheck::kChecking); },
      [&imu, &gas, &pipeline] {
        drivers::DeviceStatus imu_status = imu->status();
        const session::PipelineStatus p = pipeline->status();
        if (p.phase) imu_status.detail += "; phase " + std::string(to_string(*p.phase)) + " (confidence " +
                                          text::fixed(p.phase_confidence, 2) + ")";
        return std::vector<drivers::DeviceStatus>{imu_status, gas->status()};
      },
      *faults, sessions,
      [&writer, &pipeline] {
        const db::StoreWriterStatus w = writer->status();
        const session::PipelineStatus p = pipeline->status();
        return api::StoreHealth{w.last_committed_seq, w.commits,          w.disk_full,         w.last_error,
                                w.dropped_imu_chunks, w.queued_records,   p.dropped_imu_batches, p.late_items};
      },
      calibration,
      hand ? DaemonBackend::SimulatedImu([hand](const std::optional<api::SimulatedPose>& pose) { hand->hold(pose); })
           : DaemonBackend::SimulatedImu{},
      refits);
  const api::StaticFiles files(config.web_root.empty() ? fs::path(kDefaultWebRoot) : fs::path(config.web_root));
  if (!fs::is_directory(files.root())) log.warning("physiod: web root " + files.root().string() + " is not a folder");
  const api::RouteContext routes{backend, files, &watch, &access};
  api::ServerOptions server_options;
  server_options.body_limit_bytes = config.http_body_limit_bytes;
  server_options.faults = faults;
  server_options.log = [&log](int priority, std::string_view m) { log.log(static_cast<LogLevel>(priority), m); };
  // Every Backend call runs here, off the event loop (backend_thread.h).
  auto backend_thread = std::make_unique<BackendThread>(log, *faults);
  server_options.backend = backend_thread->executor();
  // Re-fits on two threads of their own: one computing, the other free to answer a second
  // re-fit's 429 at once (records/model_refits.h).
  auto refit_threads = std::make_unique<BackendThread>(log, *faults, 2);
  server_options.refit = refit_threads->executor();

  boost::asio::io_context ioc;
  // TLS beside plain HTTP on every listening port when tls.cert and tls.key load; a
  // certificate that does not load is logged and HTTP goes on alone (a gateway nobody
  // logs into must still serve its coach).
  std::shared_ptr<boost::asio::ssl::context> tls;
  if (!config.tls.cert.empty() && !config.tls.key.empty()) {
    try {
      tls = api::make_tls_context(config.tls.cert, config.tls.key);
    } catch (const std::exception& e) {
      log.error(std::string("physiod: tls: ") + e.what() + "; serving plain HTTP only");
    }
  } else if (!config.tls.cert.empty() || !config.tls.key.empty()) {
    log.error("physiod: tls: tls.cert and tls.key are set together or not at all; serving plain HTTP only");
  }
  std::vector<std::shared_ptr<api::Listener>> listeners;
  // Under physiod.socket systemd has bound the ports (80 and 443: physiod holds no
  // capability to bind below 1024) and passes them; else physiod binds `listen` itself.
  const ActivationResult activation = take_activation_sockets();
  if (!activation.error.empty()) {
    log.error("physiod: " + activation.error);
    return 1;
  }
  try {
    for (const ActivationSocket& socket : activation.sockets)
      listeners.push_back(
          std::make_shared<api::Listener>(ioc, api::adopt_acceptor(ioc, socket.fd), tls, routes, server_options));
    if (!activation.sockets.empty()) {
      const std::size_t n = activation.sockets.size();
      log.info("physiod: serving on the " + (n == 1 ? std::string("socket") : std::to_string(n) + " sockets") +
               " systemd passed (physiod.socket); 'listen' is not used");
    } else {
      listeners.push_back(
          std::make_shared<api::Listener>(ioc, api::bind_acceptor(ioc, *endpoint), tls, routes, server_options));
    }
  } catch (const boost::system::system_error& e) {
    log.error("physiod: cannot listen on " +
              (activation.sockets.empty() ? config.listen : std::string("a socket systemd passed")) + ": " +
              e.code().message());
    return 1;
  }
  for (const std::shared_ptr<api::Listener>& l : listeners) l->start();
  integrity.emplace(database->path(), log);
  Notifier notifier;

  boost::asio::steady_timer watchdog(ioc);
  std::function<void()> arm_watchdog = [&] {
    if (!notifier.watchdog_interval()) return;
    watchdog.expires_after(*notifier.watchdog_interval());
    watchdog.async_wait([&](boost::system::error_code e) {
      if (e) return;
      notifier.send("WATCHDOG=1");
      arm_watchdog();
    });
  };
  arm_watchdog();

  boost::asio::signal_set signals(ioc, SIGTERM, SIGINT);
  signals.async_wait([&](boost::system::error_code e, int signo) {
    if (e) return;
    log.info(std::string("physiod: ") + (signo == SIGTERM ? "SIGTERM" : "SIGINT") + ", stopping");
    notifier.send("STOPPING=1");
    for (const std::shared_ptr<api::Listener>& l : listeners) l->stop();
    watchdog.cancel();
    ioc.stop();
  });

  // SIGHUP (systemctl reload): the configuration file again. The keys that apply while
  // running are applied; each other changed key is named as needing a restart; a file that
  // does not load changes nothing.
  boost::asio::signal_set hangup(ioc, SIGHUP);
  // The token again (the key, or the file when the key is empty: a new file, or none,
  // which makes a new token, applies at once); a token that does not resolve keeps the old.
  const auto reload_token = [&](const Config& c) -> std::string {
    const ApiToken again = resolve_api_token(c, {token_file, true});
    if (!again.token) {
      log.error("physiod: SIGHUP: API token: " + again.message + "; the running token stays");
      return {};
    }
    if (*again.token == access.token) return {};
    access.token = *again.token;
    return again.origin == TokenOrigin::configuration ? "api.token" : "the token file " + token_file.string();
  };
  std::function<void()> arm_hangup = [&] {
    hangup.async_wait([&](boost::system::error_code e, int) {
      if (e) return;
      arm_hangup();
      if (!args.config_path) {
        const std::string changed = reload_token(file_config);
        log.info("physiod: SIGHUP: no --config file; " +
                 (changed.empty() ? std::string("the token is unchanged") : "applied " + changed));
        return;
      }
      notifier.send("RELOADING=1");
      const ConfigResult again = load_config(*args.config_path);
      if (!again.config) {
        log.error("physiod: SIGHUP: configuration error: " + again.error + "; the running configuration stays");
      } else {
        std::string applied, restart;
        const auto add = [](std::string& list, const std::string& key) { list += (list.empty() ? "" : ", ") + key; };
        for (const std::string& key : changed_keys(file_config, *again.config)) {
          if (!applies_without_restart(key)) {
            add(restart, key);
            continue;
          }
          if (key == "api.token") continue;  // said below, when the token in force changes
          add(applied, key);
          if (key == "log_level") log.set_threshold(level_from(again.config->log_level));
          if (key == "store.imu_retention_days") apply_retention(again.config->store.imu_retention_days);
          if (key == "api.open_read") access.open_read = again.config->api.open_read;
        }
        if (const std::string token_change = reload_token(*again.config); !token_change.empty())
          add(applied, token_change);
        // What was applied becomes the running configuration; the rest waits for a restart.
        file_config.log_level = again.config->log_level;
        file_config.store = again.config->store;
        file_config.api = again.config->api;
        log.info("physiod: SIGHUP: " + (applied.empty() ? std::string("nothing to apply") : "applied " + applied) +
                 (restart.empty() ? std::string() : "; needs a restart: " + restart));
      }
      notifier.send("READY=1");
    });
  };
  arm_hangup();

  // Ready is said only now that SIGTERM and SIGHUP are caught: a reload or a stop sent
  // the moment the dashboard is announced must find the handlers in place.
  const std::string url = url_for(listeners.front()->local_endpoint());
  log.info("physiod: devices " + std::string(config.simulate ? "simulated" : "hardware") +
           (clock.speed() != 1.0 ? " at " + text::fixed(clock.speed(), 1) + " times real time" : std::string()) +
           "; dashboard at " + url);
  if (tls) {
    std::string https;
    for (const std::shared_ptr<api::Listener>& l : listeners)
      https += std::string(https.empty() ? "" : ", ") + "https" + url_for(l->local_endpoint()).substr(4);
    log.info("physiod: tls: certificate " + config.tls.cert + "; HTTPS and WSS at " + https + " too");
  }
  notifier.send("READY=1\nSTATUS=serving " + url);

  // The last guard: a handler's exception leaves run() (Asio's contract), is logged and
  // counted, and the loop goes on (run() may be called again after one). The connections
  // catch their own first (http_session.h), so this is for what they do not foresee.
  for (;;) {
    try {
      ioc.run();
      break;
    } catch (const std::exception& e) {
      faults->count(faults->event_loop_exceptions);
      log.error(std::string("physiod: event loop: internal error: ") + e.what() + "; serving on");
    } catch (...) {
      faults->count(faults->event_loop_exceptions);
      log.error("physiod: event loop: internal error: an exception that is not a std::exception; serving on");
    }
  }
  listeners.clear();
  refit_threads.reset();
  backend_thread.reset();  // its last backend call done, before what the backend reads goes
  integrity.reset();  // waits for the check, which reads the database
  imu.reset();
  gas.reset();
  pipeline.reset();  // after the services that feed it
  writer->stop();    // commits what the pipeline queued last
  writer.reset();
  database.reset();
  log.info("physiod: stopped, database closed");
  return 0;
}

}  // namespace physiod::daemon
