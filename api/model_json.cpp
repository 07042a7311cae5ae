// FirModel <-> "Fitted model JSON" (DESIGN.md), with a validating reader.
#include "api/model_json.h"

#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "api/json_text.h"

namespace physiod::api {

namespace id = identification;
using nlohmann::json;
using nlohmann::ordered_json;

// ---------------------------------------------------------------------------------------
// Vocabulary. The JSON owns its words (they are a file format), so they are spelled here
// rather than borrowed from the model's to_string, and equal physio's option values.

namespace {

template <typename E, std::size_t N>
std::optional<E> parse_word(std::string_view s, const std::array<std::pair<E, std::string_view>, N>& words) {
  for (const auto& [e, w] : words)
    if (w == s) return e;
  return std::nullopt;
}

template <typename E, std::size_t N>
std::string_view word_of(E e, const std::array<std::pair<E, std::string_view>, N>& words) {
  for (const auto& [v, w] : words)
    if (v == e) return w;
  return "?";
}

template <typename E, std::size_t N>
std::string choices(const std::array<std::pair<E, std::string_view>, N>& words) {
  std::string s;
  for (const auto& [e, w] : words) s += (s.empty() ? "" : "|") + std::string(w);
  return s;
}

constexpr std::array<std::pair<id::Tuning, std::string_view>, 5> kTuningWords{{
    {id::Tuning::ml, "ml"},
    {id::Tuning::gcv, "gcv"},
    {id::Tuning::sure, "sure"},
    {id::Tuning::grid, "grid"},
    {id::Tuning::fixed, "fixed"},
}};
constexpr std::array<std::pair<id::NoiseMode, std::string_view>, 2> kNoiseWords{{
    {id::NoiseMode::least_squares, "ls"},
    {id::NoiseMode::joint, "joint"},
}};
constexpr std::array<std::pair<id::OffsetMode, std::string_view>, 2> kOffsetWords{{
    {id::OffsetMode::baseline, "baseline"},
    {id::OffsetMode::constant, "constant"},
}};
constexpr std::array<std::pair<id::Prewindow, std::string_view>, 2> kPrewindowWords{{
    {id::Prewindow::hold, "hold"},
    {id::Prewindow::zero, "zero"},
}};
constexpr std::array<std::pair<id::FitStatus, std::string_view>, 3> kStatusWords{{
    {id::FitStatus::ok, "ok"},
    {id::FitStatus::warning, "warning"},
    {id::FitStatus::failed, "failed"},
}};
constexpr std::array<std::pair<id::FactorStatus, std::string_view>, 3> kFactorWords{{
    {id::FactorStatus::cholesky, "cholesky"},
    {id::FactorStatus::jitter, "jitter"},
    {id::FactorStatus::eigen, "eigen"},
}};
constexpr std::array<std::pair<id::KernelKind, std::string_view>, 4> kKernelWords{{
    {id::KernelKind::tc, "tc"},
    {id::KernelKind::ss, "ss"},
    {id::KernelKind::dc, "dc"},
    {id::KernelKind::di, "di"},
}};

}  // namespace

std::string_view tuning_name(id::Tuning t) { return word_of(t, kTuningWords); }
std::optional<id::Tuning> parse_tuning(std::string_view s) { return parse_word(s, kTuningWords); }
std::string_view noise_name(id::NoiseMode m) { return word_of(m, kNoiseWords); }
std::optional<id::NoiseMode> parse_noise(std::string_view s) { return parse_word(s, kNoiseWords); }
std::string_view offset_name(id::OffsetMode m) { return word_of(m, kOffsetWords); }
std::optional<id::OffsetMode> parse_offset(std::string_view s) { return parse_word(s, kOffsetWords); }
std::string_view prewindow_name(id::Prewindow p) { return word_of(p, kPrewindowWords); }
std::optional<id::Prewindow> parse_prewindow(std::string_view s) { return parse_word(s, kPrewindowWords); }
std::string_view status_name(id::FitStatus s) { return word_of(s, kStatusWords); }
std::optional<id::FitStatus> parse_status(std::string_view s) { return parse_word(s, kStatusWords); }
std::string_view factor_name(id::FactorStatus s) { return word_of(s, kFactorWords); }
std::optional<id::FactorStatus> parse_factor(std::string_view s) { return parse_word(s, kFactorWords); }

// ---------------------------------------------------------------------------------------
// Writing.

namespace {

// JSON has no NaN or infinity: a figure that is not finite (e.g. a marginal likelihood
// that a tuning method did not compute) is written as null.
ordered_json figure(double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(nullptr); }

ordered_json vector_json(const Eigen::VectorXd& v) {
  ordered_json a = ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(figure(v(i)));
  return a;
}

ordered_json hyper_json(id::KernelKind k, const id::Hyper& h) {
  ordered_json j;
  j["c"] = figure(h.kernel.c);
  j["lambda"] = figure(h.kernel.lambda);
  if (id::has_rho(k)) j["rho"] = figure(h.kernel.rho);
  j["sigma2"] = figure(h.sigma2);
  return j;
}

}  // namespace

ordered_json model_to_json(const id::FirModel& m, const ModelChannels& channels, std::string_view software) {
  ordered_json j;
  j["kind"] = "fir";
  j["kernel"] = word_of(m.kernel, kKernelWords);
  j["order"] = m.order;
  j["sample_time_s"] = m.sample_time_s;
  j["input"] = channels.input;
  j["output"] = channels.output;
  j["hyperparameters"] = hyper_json(m.kernel, m.hyper);
  j["tuning"] = tuning_name(m.tuning);
  j["noise"] = noise_name(m.noise);
  j["sigma2_fixed"] = m.sigma2_fixed_by_user;
  j["offset"] = offset_name(m.offset);
  j["prewindow"] = prewindow_name(m.prewindow);
  j["baseline"] = {{"input", m.baseline_input}, {"output", m.baseline_output}};
  // The live input map's offset (model/identification/live.h, Input map), only where there
  // is one: a linear model's JSON stays the DESIGN.md contract as it was.
  if (m.input_offset != 0.0) j["baseline"]["input_offset"] = m.input_offset;
  j["baseline_samples"] = m.baseline_samples;
  j["impulse_response"] = vector_json(m.impulse_response);
  j["impulse_response_sd"] = vector_json(m.impulse_response_sd);
  j["step_response"] = vector_json(m.step_response);
  j["gain"] = figure(m.gain);
  j["time_index_s"] = figure(m.time_index_s);
  j["fit"] = figure(m.fit);
  j["noise_variance"] = figure(m.noise_variance);
  j["neg2_log_marglik"] = figure(m.neg2_log_marglik);
  j["dof"] = figure(m.dof);
  j["criterion"] = figure(m.criterion);
  j["n_samples"] = m.n_samples;
  j["evaluations"] = m.evaluations;
  j["factor"] = factor_name(m.factor);
  j["status"] = status_name(m.status);
  j["message"] = m.message;
  if (!m.candidates.empty()) {
    ordered_json c = ordered_json::array();
    for (const id::KernelCandidate& k : m.candidates)
      c.push_back({{"kernel", word_of(k.kernel, kKernelWords)},
                   {"hyperparameters", hyper_json(k.kernel, k.hyper)},
                   {"neg2_log_marglik", figure(k.neg2_log_marglik)}});
    j["candidates"] = std::move(c);
  }
  j["software"] = software;
  return j;
}

// ---------------------------------------------------------------------------------------
// Reading. A failed check throws Invalid, caught in model_from_json: the public result
// is a status and a message.

namespace {

struct Invalid {
  std::string message;
};

[[noreturn]] void invalid(const std::string& path, const std::string& what) {
  throw Invalid{"member '" + path + "' " + what};
}

std::string shown(const json& v) {
  std::string s = json_text(v);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

std::string join(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

const json& member(const json& obj, const std::string& parent, std::string_view key) {
  const auto it = obj.find(key);
  if (it == obj.end()) invalid(join(parent, key), "is missing");
  return *it;
}

const json* optional_member(const json& obj, std::string_view key) {
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const json& object(const json& obj, const std::string& parent, std::string_view key) {
  const json& v = member(obj, parent, key);
  if (!v.is_object()) invalid(join(parent, key), std::string("must be an object (is ") + v.type_name() + ")");
  return v;
}

double number(const json& v, const std::string& path) {
  if (!v.is_number()) invalid(path, std::string("must be a number (is ") + v.type_name() + " " + shown(v) + ")");
  return v.get<double>();
}

// A figure: a number, or null for "not computed".
double figure_of(const json& v, const std::string& path) {
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) invalid(path, std::string("must be a number or null (is ") + v.type_name() + " " + shown(v) + ")");
  return v.get<double>();
}

double number_in(const json& obj, const std::string& parent, std::string_view key, double lo, double hi,
                 bool lo_open, bool hi_open, const char* domain) {
  const std::string path = join(parent, key);
  const double x = number(member(obj, parent, key), path);
  const bool below = lo_open ? !(x > lo) : !(x >= lo);
  const bool above = hi_open ? !(x < hi) : !(x <= hi);
  if (below || above) invalid(path, std::string("must be ") + domain + " (is " + shown(member(obj, parent, key)) + ")");
  return x;
}

long long integer(const json& v, const std::string& path, long long min) {
  const bool integral = v.is_number_integer() || (v.is_number_float() && std::isfinite(v.get<double>()) &&
                                                   std::floor(v.get<double>()) == v.get<double>());
  if (!integral || v.get<double>() < static_cast<double>(min) || v.get<double>() > 1e9)
    invalid(path, "must be an integer >= " + std::to_string(min) + " (is " + shown(v) + ")");
  return static_cast<long long>(v.get<double>());
}

std::string string(const json& v, const std::string& path) {
  if (!v.is_string()) invalid(path, std::string("must be a string (is ") + v.type_name() + " " + shown(v) + ")");
  return v.get<std::string>();
}

template <typename E, std::size_t N>
E word(const json& v, const std::string& path, const std::array<std::pair<E, std::string_view>, N>& words) {
  const std::string s = string(v, path);
  const auto e = parse_word(s, words);
  if (!e) invalid(path, "must be one of " + choices(words) + " (is \"" + s + "\")");
  return *e;
}

Eigen::VectorXd vector(const json& v, const std::string& path, int expected) {
  if (!v.is_array()) invalid(path, std::string("must be an array of numbers (is ") + v.type_name() + ")");
  if (static_cast<long long>(v.size()) != expected)
    invalid(path, "has " + std::to_string(v.size()) + " values, 'order' is " + std::to_string(expected));
  Eigen::VectorXd x(expected);
  for (int i = 0; i < expected; ++i) x(i) = number(v[static_cast<std::size_t>(i)], path + "[" + std::to_string(i) + "]");
  return x;
}

id::Hyper hyper_of(const json& h, const std::string& path, id::KernelKind k) {
  id::Hyper r;
  r.kernel.c = number_in(h, path, "c", 0.0, HUGE_VAL, true, true, "> 0");
  r.kernel.lambda = number_in(h, path, "lambda", 0.0, 1.0, true, true, "in (0, 1)");
  r.kernel.rho = id::has_rho(k) ? number_in(h, path, "rho", -1.0, 1.0, true, true, "in (-1, 1)") : 0.0;
  r.sigma2 = number_in(h, path, "sigma2", 0.0, HUGE_VAL, true, true, "> 0");
  return r;
}

ModelJson read(const json& j) {
  if (!j.is_object()) throw Invalid{std::string("the model must be a JSON object (is ") + j.type_name() + ")"};
  ModelJson out;
  id::FirModel& m = out.model;
  if (const std::string kind = string(member(j, "", "kind"), "kind"); kind != "fir")
    invalid("kind", "must be \"fir\" (is \"" + kind + "\")");
  m.kernel = word(member(j, "", "kernel"), "kernel", kKernelWords);
  m.order = static_cast<int>(integer(member(j, "", "order"), "order", 1));
  m.sample_time_s = number_in(j, "", "sample_time_s", 0.0, HUGE_VAL, true, true, "> 0");
  out.channels.input = string(member(j, "", "input"), "input");
  out.channels.output = string(member(j, "", "output"), "output");
  m.hyper = hyper_of(object(j, "", "hyperparameters"), "hyperparameters", m.kernel);
  m.tuning = word(member(j, "", "tuning"), "tuning", kTuningWords);
  m.noise = word(member(j, "", "noise"), "noise", kNoiseWords);
  if (const json* v = optional_member(j, "sigma2_fixed")) {
    if (!v->is_boolean()) invalid("sigma2_fixed", std::string("must be true or false (is ") + v->type_name() + ")");
    m.sigma2_fixed_by_user = v->get<bool>();
  }
  m.offset = word(member(j, "", "offset"), "offset", kOffsetWords);
  m.prewindow = word(member(j, "", "prewindow"), "prewindow", kPrewindowWords);
  const json& baseline = object(j, "", "baseline");
  m.baseline_input = number(member(baseline, "baseline", "input"), "baseline.input");
  m.baseline_output = number(member(baseline, "baseline", "output"), "baseline.output");
  if (const json* v = optional_member(baseline, "input_offset")) m.input_offset = number(*v, "baseline.input_offset");
  if (const json* v = optional_member(j, "baseline_samples"))
    m.baseline_samples = static_cast<int>(integer(*v, "baseline_samples", 0));
  m.impulse_response = vector(member(j, "", "impulse_response"), "impulse_response", m.order);
  m.impulse_response_sd = vector(member(j, "", "impulse_response_sd"), "impulse_response_sd", m.order);
  m.step_response = vector(member(j, "", "step_response"), "step_response", m.order);
  m.gain = figure_of(member(j, "", "gain"), "gain");
  m.time_index_s = figure_of(member(j, "", "time_index_s"), "time_index_s");
  m.fit = figure_of(member(j, "", "fit"), "fit");
  m.noise_variance = figure_of(member(j, "", "noise_variance"), "noise_variance");
  m.neg2_log_marglik = figure_of(member(j, "", "neg2_log_marglik"), "neg2_log_marglik");
  m.dof = figure_of(member(j, "", "dof"), "dof");
  if (const json* v = optional_member(j, "criterion")) m.criterion = figure_of(*v, "criterion");
  m.n_samples = static_cast<int>(integer(member(j, "", "n_samples"), "n_samples", 0));
  if (const json* v = optional_member(j, "evaluations")) m.evaluations = static_cast<int>(integer(*v, "evaluations", 0));
  if (const json* v = optional_member(j, "factor")) m.factor = word(*v, "factor", kFactorWords);
  m.status = word(member(j, "", "status"), "status", kStatusWords);
  m.message = string(member(j, "", "message"), "message");
  if (const json* c = optional_member(j, "candidates")) {
    if (!c->is_array()) invalid("candidates", std::string("must be an array (is ") + c->type_name() + ")");
    for (std::size_t i = 0; i < c->size(); ++i) {
      const std::string path = "candidates[" + std::to_string(i) + "]";
      const json& e = (*c)[i];
      if (!e.is_object()) invalid(path, std::string("must be an object (is ") + e.type_name() + ")");
      id::KernelCandidate k{};
      k.kernel = word(member(e, path, "kernel"), path + ".kernel", kKernelWords);
      k.hyper = hyper_of(object(e, path, "hyperparameters"), path + ".hyperparameters", k.kernel);
      k.neg2_log_marglik = figure_of(member(e, path, "neg2_log_marglik"), path + ".neg2_log_marglik");
      m.candidates.push_back(k);
    }
  }
  out.software = string(member(j, "", "software"), "software");
  return out;
}

}  // namespace

ModelJson model_from_json(const json& j) {
  try {
    return read(j);
  } catch (const Invalid& e) {
    ModelJson r;
    r.status = ModelJsonStatus::invalid;
    r.message = e.message;
    return r;
  }
}

ModelJson parse_model_json(std::string_view text) {
  auto parsed = parse_json(text);
  if (const std::string* error = std::get_if<std::string>(&parsed)) {
    ModelJson r;
    r.status = ModelJsonStatus::syntax_error;
    r.message = "not valid JSON: " + *error;
    return r;
  }
  return model_from_json(std::get<json>(parsed));
}

}  // namespace physiod::api
