// Fitted model JSON: the contract's members, an exact round trip (hand-made and fitted
// models), and the reader's refusals naming the member at fault.
#include "api/model_json.h"

#include <gtest/gtest.h>

#include "api/calibration_json.h"
#include "api/session_json.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace physiod::api {
namespace {

namespace id = identification;
using nlohmann::json;

Eigen::VectorXd seq(int n, double a, double b) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = a * std::exp(-b * i) + 1.0 / (3.0 + i);
  return v;
}

// A model with every member away from its default, DC (rho) and auto (candidates).
id::FirModel hand_made() {
  id::FirModel m;
  m.status = id::FitStatus::warning;
  m.message = "order capped at 30 (record of 80 samples)";
  m.kernel = id::KernelKind::dc;
  m.tuning = id::Tuning::ml;
  m.noise = id::NoiseMode::joint;
  m.sigma2_fixed_by_user = true;
  m.hyper = {{123.456, 0.987654321, -0.25}, 42.0 / 7.0 + 1e-9};
  m.order = 30;
  m.sample_time_s = 1.0;
  m.offset = id::OffsetMode::constant;
  m.prewindow = id::Prewindow::zero;
  m.baseline_samples = 17;
  m.baseline_input = 0.1;
  m.baseline_output = 1026.2400000000002;
  m.impulse_response = seq(30, 12.5, 0.1);
  m.impulse_response_sd = seq(30, 0.5, 0.05);
  m.step_response = seq(30, -3.0, 0.2);
  m.gain = 2062.08;
  m.time_index_s = 44.0;
  m.fit = 0.81387306725643;
  m.noise_variance = 3456.789;
  m.neg2_log_marglik = std::numeric_limits<double>::quiet_NaN();  // not computed: null in JSON
  m.dof = 12.345;
  m.criterion = -7.5e3;
  m.n_samples = 80;
  m.evaluations = 77;
  m.factor = id::FactorStatus::jitter;
  m.candidates = {{id::KernelKind::tc, {{1.0, 0.9, 0.0}, 2.0}, 100.5},
                  {id::KernelKind::dc, {{3.0, 0.95, 0.3}, 4.0}, 99.5}};
  return m;
}

void expect_same(const id::FirModel& a, const id::FirModel& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.kernel, b.kernel);
  EXPECT_EQ(a.tuning, b.tuning);
  EXPECT_EQ(a.noise, b.noise);
  EXPECT_EQ(a.sigma2_fixed_by_user, b.sigma2_fixed_by_user);
  EXPECT_EQ(a.hyper.kernel.c, b.hyper.kernel.c);
  EXPECT_EQ(a.hyper.kernel.lambda, b.hyper.kernel.lambda);
  EXPECT_EQ(a.hyper.kernel.rho, b.hyper.kernel.rho);
  EXPECT_EQ(a.hyper.sigma2, b.hyper.sigma2);
  EXPECT_EQ(a.order, b.order);
  EXPECT_EQ(a.sample_time_s, b.sample_time_s);
  EXPECT_EQ(a.offset, b.offset);
  EXPECT_EQ(a.prewindow, b.prewindow);
  EXPECT_EQ(a.baseline_samples, b.baseline_samples);
  EXPECT_EQ(a.baseline_input, b.baseline_input);
  EXPECT_EQ(a.baseline_output, b.baseline_output);
  EXPECT_EQ(a.input_offset, b.input_offset);
  EXPECT_EQ(a.impulse_response, b.impulse_response);  // bit for bit
  EXPECT_EQ(a.impulse_response_sd, b.impulse_response_sd);
  EXPECT_EQ(a.step_response, b.step_response);
  EXPECT_EQ(a.gain, b.gain);
  EXPECT_EQ(a.time_index_s, b.time_index_s);
  EXPECT_EQ(a.fit, b.fit);
  EXPECT_EQ(a.noise_variance, b.noise_variance);
  EXPECT_TRUE(a.neg2_log_marglik == b.neg2_log_marglik || (std::isnan(a.neg2_log_marglik) && std::isnan(b.neg2_log_marglik)));
  EXPECT_EQ(a.dof, b.dof);
  EXPECT_EQ(a.criterion, b.criterion);
  EXPECT_EQ(a.n_samples, b.n_samples);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.factor, b.factor);
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].kernel, b.candidates[i].kernel);
    EXPECT_EQ(a.candidates[i].hyper.kernel.c, b.candidates[i].hyper.kernel.c);
    EXPECT_EQ(a.candidates[i].hyper.kernel.lambda, b.candidates[i].hyper.kernel.lambda);
    // rho is written for DC only; other kernels read back 0.
    EXPECT_EQ(id::has_rho(b.candidates[i].kernel) ? a.candidates[i].hyper.kernel.rho : 0.0,
              b.candidates[i].hyper.kernel.rho);
    EXPECT_EQ(a.candidates[i].hyper.sigma2, b.candidates[i].hyper.sigma2);
    EXPECT_EQ(a.candidates[i].neg2_log_marglik, b.candidates[i].neg2_log_marglik);
  }
}

TEST(ModelJson, HasTheContractMembersInOrder) {
  const auto j = model_to_json(hand_made(), {"phase", "vo2_ml_min"}, "physiod 9.8.7");
  const std::vector<std::string> contract = {
      "kind", "kernel", "order", "sample_time_s", "input", "output", "hyperparameters", "tuning", "baseline",
      "impulse_response", "impulse_response_sd", "step_response", "gain", "time_index_s", "fit", "noise_variance",
      "neg2_log_marglik", "n_samples", "software"};
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  std::size_t at = 0;
  for (const std::string& k : keys)
    if (at < contract.size() && k == contract[at]) ++at;
  EXPECT_EQ(at, contract.size()) << "the contract's members appear, in its order: " << j.dump();
  for (const char* k : {"offset", "prewindow", "noise", "dof", "status", "message", "candidates"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["kind"], "fir");
  EXPECT_EQ(j["kernel"], "dc");
  EXPECT_EQ(j["sample_time_s"], 1.0);
  EXPECT_EQ(j["input"], "phase");
  EXPECT_EQ(j["output"], "vo2_ml_min");
  EXPECT_EQ(j["software"], "physiod 9.8.7");
  EXPECT_EQ(j["tuning"], "ml");
  EXPECT_EQ(j["noise"], "joint");
  EXPECT_EQ(j["offset"], "constant");
  EXPECT_EQ(j["prewindow"], "zero");
  EXPECT_EQ(j["status"], "warning");
  EXPECT_EQ(j["hyperparameters"]["rho"], -0.25);
  EXPECT_EQ(j["baseline"]["output"], 1026.2400000000002);
  EXPECT_TRUE(j["neg2_log_marglik"].is_null()) << "JSON has no NaN";
  EXPECT_EQ(j["impulse_response"].size(), 30u);
  EXPECT_FALSE(j["candidates"][0]["hyperparameters"].contains("rho")) << "rho for DC only";
  EXPECT_TRUE(j["candidates"][1]["hyperparameters"].contains("rho"));

  id::FirModel ss = hand_made();
  ss.kernel = id::KernelKind::ss;
  ss.candidates.clear();
  const auto k = model_to_json(ss, {"a", "b"}, "x");
  EXPECT_FALSE(k["hyperparameters"].contains("rho"));
  EXPECT_FALSE(k.contains("candidates")) << "candidates for auto only";
}

TEST(ModelJson, RoundTripsExactlyThroughText) {
  const id::FirModel m = hand_made();
  const std::string text = model_to_json(m, {"phase", "vo2_ml_min"}, "physiod 9.8.7").dump(2);
  const ModelJson back = parse_model_json(text);
  ASSERT_EQ(back.status, ModelJsonStatus::ok) << back.message;
  EXPECT_EQ(back.channels.input, "phase");
  EXPECT_EQ(back.channels.output, "vo2_ml_min");
  EXPECT_EQ(back.software, "physiod 9.8.7");
  expect_same(m, back.model);
  // And through a value: an ordered_json converts to json.
  const ModelJson again = model_from_json(model_to_json(back.model, back.channels, back.software));
  ASSERT_EQ(again.status, ModelJsonStatus::ok) << again.message;
  expect_same(m, again.model);
}

TEST(ModelJson, AFittedModelPredictsTheSameAfterTheRoundTrip) {
  // A first-order response with delay 3 to a square wave, plus a small deterministic ripple.
  const int N = 300;
  Eigen::VectorXd u(N), y(N);
  double x = 0.0;
  for (int t = 0; t < N; ++t) {
    u(t) = (t / 60) % 2 ? 2.0 : 0.0;
    const double drive = t >= 3 ? u(t - 3) : 0.0;
    x = 0.9 * x + 0.1 * 50.0 * drive;
    y(t) = 800.0 + x + 3.0 * std::sin(1.7 * t);
  }
  id::FirOptions o;
  o.order = 40;
  o.baseline_samples = 50;
  const id::FirModel m = id::fit_fir(u, y, o);
  ASSERT_NE(m.status, id::FitStatus::failed) << m.message;
  const ModelJson back = parse_model_json(model_to_json(m, {"u", "y"}, "physiod test").dump());
  ASSERT_EQ(back.status, ModelJsonStatus::ok) << back.message;
  expect_same(m, back.model);
  EXPECT_EQ(id::predict(m, u), id::predict(back.model, u));
  EXPECT_EQ(id::fit_ratio(id::predict(back.model, u), y), m.fit);
}

// The live input map (model/identification/live.h): its offset is written in "baseline"
// only when there is one, read back exactly, and predict() applies it after the round trip.
TEST(ModelJson, TheInputMapsOffsetRoundTripsAndPredicts) {
  id::FirModel m = hand_made();
  m.offset = id::OffsetMode::baseline;
  m.baseline_input = 0.0;
  EXPECT_FALSE(model_to_json(m, {"phase", "vo2_ml_min"}, "x")["baseline"].contains("input_offset"))
      << "a linear model's JSON is the contract's as it was";
  m.input_offset = 0.5846153846153846;
  const ModelJson back = parse_model_json(model_to_json(m, {"phase", "vo2_ml_min"}, "x").dump());
  ASSERT_EQ(back.status, ModelJsonStatus::ok) << back.message;
  EXPECT_EQ(back.model.input_offset, m.input_offset);
  // Rest, descent, ascent, rest: the rest stays 0 on the FIR's axis, the others move by -offset.
  Eigen::VectorXd u(4);
  u << 0.0, 1.0, 2.0, 0.0;
  EXPECT_EQ(id::predict(back.model, u), id::predict(m, u));
  id::FirModel linear = m;
  linear.input_offset = 0.0;
  EXPECT_NE(id::predict(linear, u), id::predict(m, u));
  EXPECT_EQ(id::fir_input(0.0, m.input_offset), 0.0);
  EXPECT_EQ(id::fir_input(2.0, m.input_offset), 2.0 - m.input_offset);
  json bad = model_to_json(m, {"phase", "vo2_ml_min"}, "x");
  bad["baseline"]["input_offset"] = "half";
  const ModelJson refused = model_from_json(bad);
  EXPECT_NE(refused.status, ModelJsonStatus::ok);
  EXPECT_NE(refused.message.find("baseline.input_offset"), std::string::npos) << refused.message;
}

// Mutations of a valid document, each with the member the message must name.
struct BadCase {
  const char* name;
  void (*mutate)(json&);
  const char* message;
};

TEST(ModelJson, RefusesInvalidDocumentsNamingTheMember) {
  const json good = model_to_json(hand_made(), {"phase", "vo2_ml_min"}, "physiod 9.8.7");
  const std::vector<BadCase> cases = {
      {"kind missing", [](json& j) { j.erase("kind"); }, "member 'kind' is missing"},
      {"kind not fir", [](json& j) { j["kind"] = "arx"; }, "member 'kind' must be \"fir\""},
      {"kernel unknown", [](json& j) { j["kernel"] = "gauss"; }, "member 'kernel' must be one of tc|ss|dc|di"},
      {"order string", [](json& j) { j["order"] = "30"; }, "member 'order' must be an integer >= 1"},
      {"order fraction", [](json& j) { j["order"] = 29.5; }, "member 'order' must be an integer"},
      {"order zero", [](json& j) { j["order"] = 0; }, "member 'order' must be an integer >= 1"},
      {"sample time negative", [](json& j) { j["sample_time_s"] = -1; }, "member 'sample_time_s' must be > 0"},
      {"input missing", [](json& j) { j.erase("input"); }, "member 'input' is missing"},
      {"output number", [](json& j) { j["output"] = 3; }, "member 'output' must be a string"},
      {"hyperparameters array", [](json& j) { j["hyperparameters"] = json::array(); },
       "member 'hyperparameters' must be an object"},
      {"lambda missing", [](json& j) { j["hyperparameters"].erase("lambda"); },
       "member 'hyperparameters.lambda' is missing"},
      {"lambda out of (0,1)", [](json& j) { j["hyperparameters"]["lambda"] = 1.0; },
       "member 'hyperparameters.lambda' must be in (0, 1)"},
      {"rho missing for dc", [](json& j) { j["hyperparameters"].erase("rho"); },
       "member 'hyperparameters.rho' is missing"},
      {"c negative", [](json& j) { j["hyperparameters"]["c"] = -2; }, "member 'hyperparameters.c' must be > 0"},
      {"sigma2 string", [](json& j) { j["hyperparameters"]["sigma2"] = "big"; },
       "member 'hyperparameters.sigma2' must be a number"},
      {"tuning unknown", [](json& j) { j["tuning"] = "bayes"; }, "member 'tuning' must be one of ml|gcv|sure|grid|fixed"},
      {"noise unknown", [](json& j) { j["noise"] = "least_squares"; }, "member 'noise' must be one of ls|joint"},
      {"offset missing", [](json& j) { j.erase("offset"); }, "member 'offset' is missing"},
      {"prewindow unknown", [](json& j) { j["prewindow"] = "drop"; }, "member 'prewindow' must be one of hold|zero"},
      {"baseline output missing", [](json& j) { j["baseline"].erase("output"); }, "member 'baseline.output' is missing"},
      {"baseline null", [](json& j) { j["baseline"]["input"] = nullptr; }, "member 'baseline.input' must be a number"},
      {"impulse response short", [](json& j) { j["impulse_response"].erase(0); },
       "member 'impulse_response' has 29 values, 'order' is 30"},
      {"sd long", [](json& j) { j["impulse_response_sd"].push_back(1.0); },
       "member 'impulse_response_sd' has 31 values, 'order' is 30"},
      {"step response not array", [](json& j) { j["step_response"] = 5; }, "member 'step_response' must be an array"},
      {"impulse response element", [](json& j) { j["impulse_response"][7] = "x"; },
       "member 'impulse_response[7]' must be a number"},
      {"order inconsistent", [](json& j) { j["order"] = 400; }, "member 'impulse_response' has 30 values, 'order' is 400"},
      {"gain missing", [](json& j) { j.erase("gain"); }, "member 'gain' is missing"},
      {"fit string", [](json& j) { j["fit"] = "0.9"; }, "member 'fit' must be a number or null"},
      {"n_samples negative", [](json& j) { j["n_samples"] = -1; }, "member 'n_samples' must be an integer >= 0"},
      {"status unknown", [](json& j) { j["status"] = "fine"; }, "member 'status' must be one of ok|warning|failed"},
      {"message missing", [](json& j) { j.erase("message"); }, "member 'message' is missing"},
      {"software missing", [](json& j) { j.erase("software"); }, "member 'software' is missing"},
      {"candidate kernel", [](json& j) { j["candidates"][1]["kernel"] = "?"; }, "member 'candidates[1].kernel'"},
      {"candidate rho", [](json& j) { j["candidates"][1]["hyperparameters"].erase("rho"); },
       "member 'candidates[1].hyperparameters.rho' is missing"},
      {"candidates object", [](json& j) { j["candidates"] = json::object(); }, "member 'candidates' must be an array"},
      {"sigma2_fixed string", [](json& j) { j["sigma2_fixed"] = "yes"; }, "member 'sigma2_fixed' must be true or false"},
  };
  for (const BadCase& b : cases) {
    SCOPED_TRACE(b.name);
    json j = good;
    b.mutate(j);
    const ModelJson r = model_from_json(j);
    EXPECT_EQ(r.status, ModelJsonStatus::invalid);
    EXPECT_NE(r.message.find(b.message), std::string::npos) << r.message;
    // The same through text.
    EXPECT_EQ(parse_model_json(j.dump()).message, r.message);
  }
  EXPECT_EQ(model_from_json(good).status, ModelJsonStatus::ok);
  // Optional members may be absent.
  json minimal = good;
  for (const char* k : {"sigma2_fixed", "baseline_samples", "criterion", "evaluations", "factor", "candidates"})
    minimal.erase(k);
  EXPECT_EQ(model_from_json(minimal).status, ModelJsonStatus::ok) << model_from_json(minimal).message;
}

TEST(ModelJson, RefusesTextThatIsNotAModel) {
  for (const char* text : {"", "{", "{\"kind\":\"fir\",}", "nul", "\xff\xfe{}"}) {
    const ModelJson r = parse_model_json(text);
    EXPECT_EQ(r.status, ModelJsonStatus::syntax_error) << text;
    EXPECT_NE(r.message.find("not valid JSON"), std::string::npos) << r.message;
  }
  for (const char* text : {"[]", "3", "\"fir\"", "null"}) {
    const ModelJson r = parse_model_json(text);
    EXPECT_EQ(r.status, ModelJsonStatus::invalid) << text;
    EXPECT_NE(r.message.find("must be a JSON object"), std::string::npos) << r.message;
  }
  EXPECT_NE(parse_model_json("{}").message.find("member 'kind' is missing"), std::string::npos);
}

// A number beyond a double is valid JSON syntax that nlohmann's throwing parse refuses
// with out_of_range.406, not parse_error: the HTTP fuzzer found it crashing the model
// parser (tests/fuzz/corpus/http/number_overflow). Every body parser must say so.
TEST(JsonBodies, ANumberBeyondADoubleIsABadTextNotAnException) {
  const std::string text = R"({"kind": "fir", "athlete": {"name": 4E4444, "age_years": 30}})";
  const ModelJson m = parse_model_json(text);
  EXPECT_EQ(m.status, ModelJsonStatus::syntax_error);
  EXPECT_NE(m.message.find("number overflow"), std::string::npos) << m.message;
  const CalibrationJson c = parse_calibration_json(text);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.message.find("not JSON"), std::string::npos) << c.message;
  const auto s = parse_session_start(text);
  ASSERT_TRUE(std::holds_alternative<BodyError>(s));
  EXPECT_EQ(std::get<BodyError>(s).status, http::status::unsupported_media_type);
  EXPECT_EQ(std::get<BodyError>(s).message, "the body is not JSON");
}

// The starting client's clock (client_utc): RFC 3339, offsets read, implausible years and
// other kinds refused with the member named.
TEST(JsonBodies, ASessionStartReadsTheClientsClock) {
  const std::string athlete = R"("athlete": {"name": "A", "age_years": 30})";
  const auto with = [&](const std::string& member) { return parse_session_start("{" + athlete + member + "}"); };
  const auto none = with("");
  ASSERT_TRUE(std::holds_alternative<SessionStart>(none));
  EXPECT_FALSE(std::get<SessionStart>(none).client_utc);
  EXPECT_FALSE(std::get<SessionStart>(with(R"(, "client_utc": null)")).client_utc);
  const auto given = with(R"(, "client_utc": "2026-12-18T10:30:00.250+01:00")");
  ASSERT_TRUE(std::holds_alternative<SessionStart>(given)) << std::get<BodyError>(given).message;
  using namespace std::chrono;
  EXPECT_EQ(*std::get<SessionStart>(given).client_utc, sys_days{year{2026} / 12 / 18} + 9h + 30min + 250ms);
  // Not a time: the shape is wrong (400); a time no clock can have had: impossible (422).
  for (const auto& [member, status, message] : std::vector<std::tuple<std::string, http::status, std::string>>{
           {R"(, "client_utc": "2026-12-18 09:30")", http::status::bad_request, "client_utc must be an RFC 3339 time"},
           {R"(, "client_utc": 1766050200)", http::status::bad_request, "client_utc must be an RFC 3339 time"},
           {R"(, "client_utc": "1970-01-01T00:00:00Z")", http::status::unprocessable_entity,
            "is not a plausible time (years 2025 to 2099)"},
           {R"(, "client_utc": "2150-01-01T00:00:00Z")", http::status::unprocessable_entity, "is not a plausible time"}}) {
    const auto r = with(member);
    ASSERT_TRUE(std::holds_alternative<BodyError>(r)) << member;
    EXPECT_EQ(std::get<BodyError>(r).status, status) << member;
    EXPECT_NE(std::get<BodyError>(r).message.find(message), std::string::npos) << std::get<BodyError>(r).message;
  }
}

// The session list's query: each parameter read and checked, a bad one named (400).
TEST(JsonBodies, ASessionListQueryReadsItsParameters) {
  const auto q = parse_session_query("token=abc&limit=5&before=12&athlete=Ann%20B%C3%A9&from=2026-12-01T00:00:00Z&to=2026-12-18T10:30:00%2B01:00");
  ASSERT_TRUE(std::holds_alternative<SessionQuery>(q)) << std::get<BodyError>(q).message;
  const SessionQuery& s = std::get<SessionQuery>(q);
  EXPECT_EQ(s.limit, 5);
  EXPECT_EQ(s.before, 12);
  EXPECT_EQ(s.athlete, "Ann B\xC3\xA9");
  using namespace std::chrono;
  EXPECT_EQ(s.from, sys_days{year{2026} / 12 / 1});
  EXPECT_EQ(s.to, sys_days{year{2026} / 12 / 18} + 9h + 30min);
  const auto none = parse_session_query("");
  ASSERT_TRUE(std::holds_alternative<SessionQuery>(none));
  EXPECT_EQ(std::get<SessionQuery>(none).limit, kSessionPageDefault);
  EXPECT_FALSE(std::get<SessionQuery>(none).before || std::get<SessionQuery>(none).athlete);
  EXPECT_EQ(std::get<SessionQuery>(parse_session_query("limit=100")).limit, 100);
  for (const auto& [query, needle] : std::vector<std::pair<std::string, std::string>>{
           {"limit=0", "limit must be a whole number from 1 to 100"},
           {"limit=101", "limit"},
           {"limit=5x", "limit"},
           {"limit=", "limit"},
           {"before=0", "before must be a session id"},
           {"before=-3", "before"},
           {"before=99999999999999999999", "before"},
           {"athlete=", "athlete must be a name"},
           {"athlete=%FF", "athlete is not percent-encoded UTF-8"},
           {"athlete=%4", "athlete is not percent-encoded UTF-8"},
           {"from=2026-12-01", "from must be an RFC 3339 time"},
           {"to=yesterday", "to must be an RFC 3339 time"}}) {
    const auto r = parse_session_query(query);
    ASSERT_TRUE(std::holds_alternative<BodyError>(r)) << query;
    EXPECT_EQ(std::get<BodyError>(r).status, http::status::bad_request) << query;
    EXPECT_NE(std::get<BodyError>(r).message.find(needle), std::string::npos) << std::get<BodyError>(r).message;
  }
}

TEST(ModelJson, VocabularyMatchesPhysioOptions) {
  EXPECT_EQ(parse_tuning("gcv"), id::Tuning::gcv);
  EXPECT_EQ(parse_tuning("GCV"), std::nullopt);
  EXPECT_EQ(parse_noise("ls"), id::NoiseMode::least_squares);
  EXPECT_EQ(parse_offset("constant"), id::OffsetMode::constant);
  EXPECT_EQ(parse_prewindow("zero"), id::Prewindow::zero);
  EXPECT_EQ(parse_status("failed"), id::FitStatus::failed);
  EXPECT_EQ(parse_factor("eigen"), id::FactorStatus::eigen);
  for (id::Tuning t : {id::Tuning::fixed, id::Tuning::ml, id::Tuning::gcv, id::Tuning::sure, id::Tuning::grid})
    EXPECT_EQ(parse_tuning(tuning_name(t)), t);
  EXPECT_EQ(noise_name(id::NoiseMode::joint), "joint");
  EXPECT_EQ(offset_name(id::OffsetMode::baseline), "baseline");
  EXPECT_EQ(prewindow_name(id::Prewindow::hold), "hold");
  EXPECT_EQ(status_name(id::FitStatus::ok), "ok");
  EXPECT_EQ(factor_name(id::FactorStatus::cholesky), "cholesky");
}

}  // namespace
}  // namespace physiod::api
