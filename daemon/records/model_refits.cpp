// Re-fits of a stored session's models (see model_refits.h).
#include "daemon/records/model_refits.h"

#include <future>
#include <nlohmann/json.hpp>
#include <thread>

#include "api/json_text.h"
#include "api/model_json.h"
#include "db/session_reader.h"
#include "db/session_store.h"
#include "model/identification/fir.h"
#include "model/signal/session_csv.h"

namespace physiod::daemon::records {
namespace {

using api::ExportReply;
using api::Outcome;

// The whole-session model's options as stored (live_model_json.cpp final_options_json):
// the FIR options, and the output's column of the grid.
struct StoredOptions {
  identification::FirOptions fir;
  std::string column;
  std::string error;  // set: the stored options cannot be read
};

StoredOptions read_options(const std::string& text) {
  StoredOptions o;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  const auto word = [&j](const char* key) { return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string(); };
  const auto kernel = identification::parse_kernel(word("kernel"));
  const auto offset = api::parse_offset(word("offset"));
  const auto prewindow = api::parse_prewindow(word("prewindow"));
  const auto tuning = api::parse_tuning(word("tune"));
  const auto noise = api::parse_noise(word("noise"));
  o.column = word("output");
  if (!kernel || !offset || !prewindow || !tuning || !noise || o.column.empty() || !j.contains("order") ||
      !j["order"].is_number_integer() || !j.contains("baseline_samples") || !j["baseline_samples"].is_number_integer()) {
    o.error = "its stored options cannot be read: " + text;
    return o;
  }
  o.fir.kernel = *kernel;
  o.fir.order = j["order"].get<int>();
  o.fir.baseline_samples = j["baseline_samples"].get<int>();
  o.fir.offset = *offset;
  o.fir.prewindow = *prewindow;
  o.fir.tune.tuning = *tuning;
  o.fir.tune.noise = *noise;
  return o;
}

}  // namespace

ExportReply refit_stored_model(const db::Database& db, std::int64_t id, const api::RefitRequest& request,
                               const std::string& software) {
  const std::string which = "session " + std::to_string(id);
  const std::optional<db::StoredSession> session = db::find_session(db, id);
  if (!session) return ExportReply{Outcome::not_found, "no " + which};
  if (session->state == db::SessionState::running || session->state == db::SessionState::recovering)
    return ExportReply{Outcome::conflict, which + " is " + db::to_text(session->state) +
                                          ": its grid and whole-session models are stored at its end"};
  const std::optional<db::StoredGrid> grid = db::read_grid(db, id);
  const db::ModelOutput output = request.output == api::ModelOutput::vo2 ? db::ModelOutput::vo2 : db::ModelOutput::vco2;
  std::optional<db::StoredModel> whole;
  for (const db::StoredModel& m : db::read_models(db, id, 0, SIZE_MAX))
    if (m.output == output && m.kind == db::kWholeSessionModel) whole = m;
  if (!grid || !whole)
    return ExportReply{Outcome::not_found, which + " has no whole-session " + db::to_text(output) +
                                           " model to fit again (too short, or stored before physiod kept the grid)"};
  StoredOptions options = read_options(whole->options_json);
  if (!options.error.empty()) return ExportReply{Outcome::unprocessable, which + "'s " + db::to_text(output) + " model: " + options.error};
  identification::FirOptions& o = options.fir;
  if (request.kernel) {
    o.auto_kernel = *request.kernel == "auto";
    if (!o.auto_kernel) o.kernel = *identification::parse_kernel(*request.kernel);
  }
  if (request.order) o.order = *request.order;

  const signal::SessionCsv csv = signal::parse_session_csv(grid->csv);
  const signal::Channel* in = csv.find("phase");
  const signal::Channel* out = csv.find(options.column);
  if (csv.status != signal::CsvStatus::ok || !in || !out)
    return ExportReply{Outcome::unprocessable, which + "'s stored grid cannot be read (" + csv.message + ")"};
  const signal::GriddedPair g = signal::grid_input_output(in->series, out->series, o.sample_time_s);
  if (g.status != signal::GridStatus::ok) return ExportReply{Outcome::unprocessable, which + "'s grid: " + g.message};
  const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(g.input.data(), static_cast<Eigen::Index>(g.input.size()));
  const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(g.output.data(), static_cast<Eigen::Index>(g.output.size()));
  const identification::FirModel m = identification::fit_fir(u, y, o);
  if (m.status == identification::FitStatus::failed)
    return ExportReply{Outcome::unprocessable, which + ": the " + db::to_text(output) + " fit failed: " + m.message};
  ExportReply r;
  r.content_type = "application/json";
  r.filename = "session-" + std::to_string(id) + "-" + db::to_text(output) + "-model-" +
               std::string(identification::to_string(m.kernel)) + "-" + std::to_string(m.order) + ".json";
  r.body = api::json_text(api::model_to_json(m, api::ModelChannels{"phase", options.column}, software));
  r.session_state = db::to_text(session->state);
  return r;
}

ModelRefits::ModelRefits(std::filesystem::path database, std::string software, std::chrono::milliseconds bound)
    : database_(std::move(database)), software_(std::move(software)), bound_(bound) {}

ExportReply ModelRefits::refit(std::int64_t id, const api::RefitRequest& request) const {
  if (busy_->exchange(true))
    return ExportReply{Outcome::too_many_requests, "a re-fit is running; one at a time (each is bounded to " +
                                                   std::to_string(kBound.count() / 1000) + " s)"};
  auto done = std::make_shared<std::promise<ExportReply>>();
  std::future<ExportReply> reply = done->get_future();
  std::thread([done, busy = busy_, path = database_, software = software_, id, request] {
    // Free before the answer is handed over: a client that asks again as soon as it has
    // its answer finds none running.
    try {
      const db::Database db = db::Database::open(path);
      ExportReply r = refit_stored_model(db, id, request, software);
      *busy = false;
      done->set_value(std::move(r));
    } catch (...) {
      *busy = false;
      done->set_exception(std::current_exception());
    }
  }).detach();
  if (reply.wait_for(bound_) != std::future_status::ready)
    throw api::Unavailable("the re-fit did not finish within " + std::to_string(bound_.count() / 1000) +
                           " s; ask for a smaller order or one kernel");
  try {
    return reply.get();
  } catch (const db::DbError& e) {
    if (db::is_unavailable(e)) throw api::Unavailable(std::string("the database cannot answer now: ") + e.what());
    throw;
  }
}

}  // namespace physiod::daemon::records
