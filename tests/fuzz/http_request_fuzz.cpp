// libFuzzer target for physiod's HTTP request path, as a client's bytes meet it: Beast's
// request parser with the server's limits (api/server_options.h), the router
// (api/router.h: targets, methods, the health JSON, the static-file resolver and its
// traversal defence), the JSON body parsers of api/ (model and calibration JSON, as a
// body arrives), and, after a WebSocket upgrade, the frames a client sends to the watch
// (Beast's server-side websocket stream with the watch's message limit). Built with clang
// by scripts/fuzz, which ctest runs for 20 s on the corpus in tests/fuzz/corpus/http/.
//
// Input: byte 0 sets the split of the bytes into reads (1 + b % 64 bytes; 0: one read);
// the rest is what the client sends. Besides the sanitizers' checks, it traps when:
//   routing throws; a status is outside 100..599; a JSON response (every error, health)
//   is not valid JSON or not UTF-8, or an error lacks {"error":{"status","reason",
//   "message"}} with the response's status; a HEAD response has a body; a file outside
//   the web root is served (its text, kSecret, in a response that is not JSON); a body
//   parser throws instead of returning its status.
#include <boost/beast/_experimental/test/stream.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <unistd.h>

#include "api/calibration_json.h"
#include "api/model_json.h"
#include "api/router.h"
#include "api/server_options.h"
#include "api/static_files.h"
#include "api/watch_commands.h"
#include "api/watch_session.h"
#include "model/text/utf8.h"

// Beast's assertions stay on (scripts/fuzz builds with BOOST_ENABLE_ASSERT_HANDLER), save
// one that upstream found false and removed (boostorg/beast pull request 2861, Boost
// 1.86): parse_chunk_header's `n >= 5` fires when a final chunk "0\r\n" arrives split
// before its CRLF; the code after it returns need_more, as it should. Debian 12's Boost
// 1.74 still has it; physiod's builds define NDEBUG, which leaves it out.
namespace boost {
void assertion_failed(char const* expr, char const*, char const* file, long) {
  if (std::string_view(expr) == "n >= 5" && std::string_view(file).ends_with("http/impl/basic_parser.ipp")) return;
  __builtin_trap();
}
void assertion_failed_msg(char const*, char const*, char const*, char const*, long) { __builtin_trap(); }
}  // namespace boost

namespace {

namespace api = physiod::api;
namespace beast = boost::beast;
namespace http = beast::http;
namespace fs = std::filesystem;

constexpr std::string_view kSecret = "OUTSIDE-THE-WEB-ROOT";

void check(bool ok) {
  if (!ok) __builtin_trap();
}

// Health carries text from the request (its target, a header), as a device's message or
// the database path would carry outside text in physiod.
class EchoBackend final : public api::Backend {
 public:
  api::HealthReport health() const override {
    api::HealthReport h;
    h.version = "fuzz";
    h.database = {echo, "open", 1, "wal", true, "ok"};
    h.devices.push_back({"gas", "simulated", "streaming", echo});
    return h;
  }
  // Echoes the athlete's name back, so a fuzzed name travels through the JSON writer.
  api::SessionReply start_session(const api::SessionStart& r) override {
    api::SessionView v;
    v.athlete = (r.athlete ? r.athlete->name : std::string()) + echo;
    return {api::Outcome::created, "", v};
  }
  api::SessionReply stop_session(std::int64_t id) override {
    return {api::Outcome::not_found, "no session " + std::to_string(id), {}};
  }
  api::SessionReply session(std::int64_t id) const override {
    return {api::Outcome::not_found, "no session " + std::to_string(id) + echo, {}};
  }
  // Every view the query names (its athlete echoed, as a name the JSON must carry safely).
  api::SessionPage sessions(const api::SessionQuery& q) const override {
    api::SessionPage page;
    api::SessionView v;
    v.id = q.before ? *q.before - 1 : 1;
    v.athlete = q.athlete.value_or("") + echo;
    page.sessions.assign(static_cast<std::size_t>(q.limit % 3), v);
    page.next_before = q.before;
    return page;
  }
  api::SessionReply delete_session(std::int64_t id) override {
    return {id % 2 ? api::Outcome::deleted : api::Outcome::conflict, "session" + echo, {}};
  }
  // The marker's text and the athletes' fields echoed, for the JSON writer to carry.
  api::MarkerReply add_marker(std::int64_t id, const api::MarkerRequest& r) override {
    return {api::Outcome::created, "", api::MarkerView{id, r.t_s.value_or(0.0), r.text + echo}};
  }
  api::ExportReply export_session(std::int64_t id, api::SessionExport) const override {
    return {api::Outcome::ok, "", "text/csv", "s" + std::to_string(id) + ".csv", "t\n" + echo, "running"};
  }
  api::StreamedExport export_imu(std::int64_t id, api::ImuFormat) const override {
    api::StreamedExport e;
    e.content_type = "text/csv";
    e.filename = "s" + std::to_string(id) + ".csv";
    e.next = [n = 0, echo = echo]() mutable -> std::optional<std::string> {
      if (n++ == 2) return std::nullopt;
      return "t_s\n" + echo;
    };
    return e;
  }
  std::vector<api::AthleteView> athletes() const override { return {athlete_view(1, {echo})}; }
  api::AthleteReply create_athlete(const api::AthleteFields& f) override {
    return {api::Outcome::created, "", athlete_view(1, f)};
  }
  api::AthleteReply athlete(std::int64_t id) const override {
    return {api::Outcome::not_found, "no athlete " + std::to_string(id) + echo, {}};
  }
  api::AthleteReply update_athlete(std::int64_t id, const api::AthleteFields& f) override {
    return {api::Outcome::ok, "", athlete_view(id, f)};
  }
  api::AthleteReply delete_athlete(std::int64_t id, bool cascade) override {
    return {cascade ? api::Outcome::deleted : api::Outcome::conflict, "athlete " + std::to_string(id) + echo, {}};
  }
  api::ExportReply export_athlete(std::int64_t id) const override {
    return {api::Outcome::ok, "", "application/json", "a" + std::to_string(id) + ".json", "{}", {}};
  }
  // The procedure's state and the stored calibrations carry the echo (a stored JSON's
  // text and a refusal's reason), and every parsed pose and request reaches here.
  api::ProcedureReply start_calibration(const api::ProcedureRequest&) override {
    return {api::Outcome::created, "", procedure()};
  }
  api::ProcedureReply calibration_procedure() const override { return {api::Outcome::ok, "", procedure()}; }
  api::ProcedureReply command_calibration(api::ProcedureCommand, std::optional<int> pose) override {
    api::ProcedureStatus s = procedure();
    s.progress.pose = pose.value_or(1) % 12;
    return {api::Outcome::ok, "", s};
  }
  std::vector<api::CalibrationView> calibrations() const override { return {{1, echo, true, echo}}; }
  api::CalibrationReply calibration(std::int64_t id) const override {
    return {api::Outcome::ok, "", api::CalibrationView{id, echo, false, "{\"sensor\":\"accel\"}"}};
  }
  api::CalibrationReply activate_calibration(std::int64_t id) override {
    return {api::Outcome::unprocessable, "calibration " + std::to_string(id) + echo, {}};
  }
  api::CalibrationReply import_calibration(const std::string& json) override {
    return {api::Outcome::created, "", api::CalibrationView{1, echo, false, json}};
  }
  api::SimulationReply hold_simulated_imu(const std::optional<api::SimulatedPose>&) override {
    return {api::Outcome::ok, echo};
  }
  api::ExportReply refit_model(std::int64_t id, const api::RefitRequest& r) const override {
    return {id % 2 ? api::Outcome::ok : api::Outcome::too_many_requests, "refit" + echo, "application/json",
            "m.json", r.kernel.value_or("") + echo, "stopped"};
  }
  api::ProcedureStatus procedure() const {
    api::ProcedureStatus s;
    s.progress.total = 12;
    s.progress.pose = 0;
    s.progress.target_text = echo;
    s.progress.last_event.kind = physiod::calibration::EventKind::pose_refused;
    s.progress.last_event.reason = echo;
    s.reference.source = echo;
    return s;
  }
  api::AthleteView athlete_view(std::int64_t id, api::AthleteFields f) const {
    f.notes += echo;
    return {id, std::move(f), "", echo, {}};
  }
  std::string echo;
};

// A web root with a page, a JSON file, a folder, and links out of it (to a file holding
// kSecret and to /etc), made once per process.
const fs::path& web_root() {
  static const fs::path root = [] {
    const fs::path base = fs::temp_directory_path() / ("physiod-http-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(base / "web" / "sub");
    std::ofstream(base / "web" / "index.html") << "<!doctype html><title>t</title>";
    std::ofstream(base / "web" / "data.json") << "{\"a\": 1}";
    std::ofstream(base / "web" / "sub" / "x.js") << "export const x = 1;";
    std::ofstream(base / "outside.txt") << kSecret;
    std::error_code ec;
    fs::create_symlink(base / "outside.txt", base / "web" / "link.txt", ec);
    fs::create_directory_symlink("/etc", base / "web" / "etc", ec);
    return base / "web";
  }();
  return root;
}

void check_response(const api::Request& req, const api::Response& res) {
  const unsigned status = res.result_int();
  check(status >= 100 && status <= 599);
  if (req.method() == http::verb::head) check(res.body().empty());
  // A file's bytes (health and errors may echo the request, which may hold kSecret).
  if (res[http::field::content_type] != "application/json") check(res.body().find(kSecret) == std::string::npos);
  if (res[http::field::content_type] != "application/json" || res.body().empty()) return;
  check(physiod::text::is_valid_utf8(res.body()));
  const nlohmann::json j = nlohmann::json::parse(res.body(), nullptr, false);
  check(!j.is_discarded());
  if (status >= 400) {
    check(j.contains("error") && j["error"].is_object());
    const nlohmann::json& e = j["error"];
    check(e.contains("status") && e["status"] == status);
    check(e.contains("reason") && e["reason"].is_string());
    check(e.contains("message") && e["message"].is_string());
  }
}

// The body parsers return a status and a message; they must not throw.
void parse_bodies(const std::string& body) {
  const api::ModelJson m = api::parse_model_json(body);
  check(m.status == api::ModelJsonStatus::ok || !m.message.empty());
  (void)api::parse_calibration_json(body);
}

// After an upgrade: the watch's server-side stream reads what the client sends, with
// the watch's limit, until an error or the end of the bytes.
void run_websocket(const api::Request& upgrade, std::string_view client_bytes) {
  boost::asio::io_context ioc;
  beast::websocket::stream<beast::test::stream> ws(ioc);
  beast::test::stream client(ioc);
  ws.next_layer().connect(client);
  ws.read_message_max(api::kWatchMaxClientMessage);
  beast::error_code ec;
  ws.accept(upgrade, ec);
  if (ec) return;
  client.write_some(boost::asio::buffer(client_bytes.data(), client_bytes.size()), ec);
  client.close();
  beast::flat_buffer buffer;
  api::WatchSelection selection;
  for (int frames = 0; frames < 64 && !ec; ++frames) {
    ws.read(buffer, ec);
    check(buffer.size() <= api::kWatchMaxClientMessage);
    if (!ec) {
      // The watch command parser: every message gets one JSON frame of its class.
      const api::WatchFrame reply = api::watch_reply(beast::buffers_to_string(buffer.data()), ws.got_text(), selection);
      const nlohmann::json j = nlohmann::json::parse(reply.text, nullptr, false);
      check(j.is_object() && j.value("class", "") == api::to_string(reply.cls));
    }
    buffer.consume(buffer.size());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = data[0] == 0 ? size : 1 + data[0] % 64;
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);

  static const api::StaticFiles files(web_root());
  static EchoBackend backend;
  // A token, which half of the inputs are given when they bring no Authorization of their
  // own, so that the routes behind the access check are fuzzed too; the other half, and
  // inputs with their own header, fuzz the check.
  static const api::AccessPolicy access{"fuzz-token-0123456789abcdef", false};
  const api::RouteContext ctx{backend, files, nullptr, &access};
  const bool lend_token = (size & 1) != 0;
  const api::Caller caller{(size & 2) != 0};
  const api::ServerOptions options;

  // Requests one after another on one connection (keep-alive), fed in reads of `chunk`
  // bytes, as http::async_read would hand them to the parser.
  std::size_t at = 0;  // bytes of `bytes` given to the parser so far
  std::string pending;
  for (int request = 0; request < 8; ++request) {
    http::request_parser<http::string_body> parser;
    parser.body_limit(options.body_limit_bytes);
    parser.header_limit(options.header_limit_bytes);
    parser.eager(true);
    beast::error_code ec;
    bool need_more = false;  // the parser used what it has and waits for more bytes
    while (!parser.is_done()) {
      if (pending.empty() || need_more) {
        if (at >= bytes.size()) {
          // As http::read does: no byte of a new request is the end of the stream;
          // otherwise the parser is told the stream ended (a body to EOF completes).
          if (parser.got_some()) parser.put_eof(ec);
          break;
        }
        const std::size_t n = std::min(chunk, bytes.size() - at);
        pending.append(bytes.substr(at, n));
        at += n;
      }
      ec = {};
      const std::size_t used = parser.put(boost::asio::buffer(pending), ec);
      pending.erase(0, used);
      need_more = ec == http::error::need_more || (!ec && used == 0);
      if (ec && !need_more) break;
    }
    if (!parser.is_done()) return 0;  // a parse error: the server answers 400/413/431 and closes
    api::Request req = parser.release();
    backend.echo = std::string(req.target()) + " " + std::string(req[http::field::user_agent]);
    if (!req.body().empty()) parse_bodies(req.body());
    if (api::is_watch_upgrade(req)) {
      run_websocket(req, pending + std::string(bytes.substr(at)));
      return 0;
    }
    if (lend_token && req[http::field::authorization].empty())
      req.set(http::field::authorization, "Bearer " + access.token);
    api::Response res = api::route(req, ctx, caller);
    check_response(req, res);
    check(res.result() != http::status::unauthorized || res.body().find(access.token) == std::string::npos);
    if (!res.keep_alive()) return 0;
  }
  return 0;
}
