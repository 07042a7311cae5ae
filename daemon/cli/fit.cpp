// physio fit: kernel-regularised FIR identification of one output channel of a session
// CSV from one input channel (METHOD.md section 2), offline. Reads the CSV, puts the pair
// on the 1-s grid (input held, output interpolated), calls fit_fir, writes the fitted
// model JSON (DESIGN.md) and a one-line summary on stderr.
// Exit codes: 0 fitted (possibly with a warning in the summary), 1 bad data or a failed
// fit, 2 bad usage; every failure is one line on stderr.
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "api/json_text.h"
#include "api/model_json.h"
#include "daemon/cli/command.h"
#include "daemon/cli/text_file.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/options.h"
#include "model/identification/fir.h"
#include "model/identification/process_model.h"
#include "model/signal/session_csv.h"
#include "physiod_version.h"

namespace physiod::cli {
namespace {

namespace id = identification;

constexpr std::string_view kName = "physio fit";
constexpr std::string_view kUsage =
    "--csv FILE --input COL --output COL [--kernel tc|ss|dc|di|auto] [--order N]\n"
    "       [--tune ml|gcv|sure|grid|fixed] [--noise ls|joint] [--lambda X] [--rho X] [--c X]\n"
    "       [--sigma2 X] [--baseline-samples K] [--offset baseline|constant] [--prewindow hold|zero]\n"
    "       [--compare] [--validate-from T] [--json OUT]\n"
    "  --compare adds first-, second- and third-order process models with delay, fitted by\n"
    "  output error, beside the FIR model (seed 5.2.3). --validate-from T estimates on the\n"
    "  samples before session time T and reports each model's fit on the rest as well.\n"
    "  FILE is a session CSV ('-': stdin); the model JSON goes to OUT (default '-': stdout).\n"
    "  Defaults: SS kernel, order 400, marginal-likelihood tuning, least-squares noise variance,\n"
    "  baseline offset over the first 150 samples, input held before the record.";

// The shortest record fit_fir accepts (its own check, in fir.cpp: the least-squares noise
// variance needs kMinResidualSamples residuals and the order at least 10 lags). Checked
// here too so that the message can say what the grid holds.
constexpr int kMinSamples = id::kMinResidualSamples + 10;

struct FitArgs {
  std::string csv;
  std::string input;
  std::string output;
  std::string json_out = "-";
  bool compare = false;
  std::optional<double> validate_from_s;
  id::FirOptions options;
};

double number_option(const ParsedOption& opt, double lo, double hi, bool lo_open, bool hi_open,
                     std::string_view domain) {
  const auto v = to_double(opt.value);
  const bool ok = v && (lo_open ? *v > lo : *v >= lo) && (hi_open ? *v < hi : *v <= hi);
  if (!ok) bad_value(opt, domain);
  return *v;
}

constexpr OptionSpec kOptions[] = {
    {"--csv"},    {"--input"},  {"--output"}, {"--kernel"},           {"--order"},  {"--tune"},
    {"--noise"},  {"--lambda"}, {"--rho"},    {"--c"},                {"--sigma2"}, {"--baseline-samples"},
    {"--offset"}, {"--prewindow"}, {"--json"}, {"--validate-from"}, {"--compare", false}};

FitArgs parse_args(const Args& args) {
  FitArgs a;
  for (const ParsedOption& opt : parse_options(args, kOptions).options) {
    const std::string& value = opt.value;
    id::FirOptions& o = a.options;
    if (opt.name == "--compare") {
      a.compare = true;
    } else if (opt.name == "--csv") {
      a.csv = value;
    } else if (opt.name == "--input") {
      a.input = value;
    } else if (opt.name == "--output") {
      a.output = value;
    } else if (opt.name == "--json") {
      a.json_out = value;
    } else if (opt.name == "--kernel") {
      if (value == "auto") {
        o.auto_kernel = true;
      } else if (const auto k = id::parse_kernel(value)) {
        o.kernel = *k;
        o.auto_kernel = false;
      } else {
        bad_value(opt, "tc|ss|dc|di|auto");
      }
    } else if (opt.name == "--order") {
      const auto n = to_int(value);
      if (!n || *n < 1) bad_value(opt, "an integer >= 1");
      o.order = *n;
    } else if (opt.name == "--tune") {
      const auto t = api::parse_tuning(value);
      if (!t) bad_value(opt, "ml|gcv|sure|grid|fixed");
      o.tune.tuning = *t;
    } else if (opt.name == "--noise") {
      const auto n = api::parse_noise(value);
      if (!n) bad_value(opt, "ls|joint");
      o.tune.noise = *n;
    } else if (opt.name == "--lambda") {
      o.kernel_params.lambda = number_option(opt, 0.0, 1.0, true, true, "a number in (0, 1)");
    } else if (opt.name == "--rho") {
      o.kernel_params.rho = number_option(opt, -1.0, 1.0, true, true, "a number in (-1, 1)");
    } else if (opt.name == "--c") {
      o.kernel_params.c = number_option(opt, 0.0, HUGE_VAL, true, true, "a number > 0");
    } else if (opt.name == "--sigma2") {
      o.sigma2 = number_option(opt, 0.0, HUGE_VAL, true, true, "a number > 0");
    } else if (opt.name == "--baseline-samples") {
      const auto k = to_int(value);
      if (!k || *k < 1) bad_value(opt, "an integer >= 1");
      o.baseline_samples = *k;
    } else if (opt.name == "--offset") {
      const auto m = api::parse_offset(value);
      if (!m) bad_value(opt, "baseline|constant");
      o.offset = *m;
    } else if (opt.name == "--validate-from") {
      a.validate_from_s = number_option(opt, -HUGE_VAL, HUGE_VAL, false, false, "a session time in s");
    } else if (opt.name == "--prewindow") {
      const auto p = api::parse_prewindow(value);
      if (!p) bad_value(opt, "hold|zero");
      o.prewindow = *p;
    }
  }
  if (a.csv.empty()) throw UsageError{"--csv FILE is required"};
  if (a.input.empty()) throw UsageError{"--input COL is required"};
  if (a.output.empty()) throw UsageError{"--output COL is required"};
  if (a.input == a.output) throw UsageError{"--input and --output name the same column '" + a.input + "'"};
  return a;
}

int data_error(Io& io, const std::string& message) { return report_failure(io, kName, message); }

std::string summary(const id::FirModel& m, const FitArgs& a) {
  std::ostringstream s;
  s << std::setprecision(4);
  s << kName << ": " << a.input << " -> " << a.output << ": " << id::to_string(m.kernel) << " kernel"
    << (a.options.auto_kernel ? " (auto)" : "") << ", order " << m.order << ", " << api::tuning_name(m.tuning)
    << " tuning (noise " << api::noise_name(m.noise) << "): c = " << m.hyper.kernel.c
    << ", lambda = " << std::setprecision(6) << m.hyper.kernel.lambda << std::setprecision(4);
  if (id::has_rho(m.kernel)) s << ", rho = " << m.hyper.kernel.rho;
  s << ", sigma2 = " << m.hyper.sigma2 << "; fit " << std::fixed << std::setprecision(4) << m.fit << " ("
    << std::setprecision(1) << 100.0 * m.fit << " %), gain " << std::defaultfloat << std::setprecision(5) << m.gain
    << ", time index " << std::setprecision(4) << m.time_index_s << " s, N = " << m.n_samples << " samples, offset "
    << api::offset_name(m.offset);
  if (m.status == id::FitStatus::warning) s << "; warning: " << m.message;
  else if (!m.message.empty()) s << "; note: " << m.message;
  std::string line = s.str();
  for (char& c : line)
    if (c == '\n') c = ' ';  // one line, whatever the model's message holds
  return line;
}

// The FIR model and (with --compare) the order-1..3 process models side by side: fit on
// the estimation samples and, when there is a validation part, on it, every model
// simulated from the start of the record with the same offsets (seed 5.2.3).
nlohmann::json comparison(const id::FirModel& fir, const Eigen::VectorXd& u_all, const Eigen::VectorXd& y_all, int n_est,
                          const signal::Grid& grid, bool process_models, std::vector<std::string>& lines) {
  const int n_all = static_cast<int>(u_all.size()), n_val = n_all - n_est;
  nlohmann::json c;
  c["estimation"] = {{"t_from_s", grid.at(0)}, {"t_to_s", grid.at(static_cast<std::size_t>(n_est - 1))}, {"n_samples", n_est}};
  if (n_val > 0) {
    c["validation"] = {{"t_from_s", grid.at(static_cast<std::size_t>(n_est))}, {"t_to_s", grid.at(grid.n - 1)},
                       {"n_samples", n_val}};
  } else {
    c["validation"] = nullptr;
  }
  auto fits = [&](const Eigen::VectorXd& y_hat, nlohmann::json& j) {
    j["fit"] = id::fit_ratio(y_hat.head(n_est), y_all.head(n_est));
    j["fit_validation"] = n_val > 0 ? nlohmann::json(id::fit_ratio(y_hat.tail(n_val), y_all.tail(n_val))) : nlohmann::json();
  };
  auto line_of = [](const std::string& name, const nlohmann::json& j, const std::string& params) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(4) << "physio fit: compare " << name << ": fit " << j["fit"].get<double>();
    if (!j["fit_validation"].is_null()) s << ", validation fit " << j["fit_validation"].get<double>();
    return s.str() + params;
  };
  nlohmann::json models = nlohmann::json::array();
  nlohmann::json f = {{"model", "fir"}, {"kernel", std::string(id::to_string(fir.kernel))}, {"order", fir.order}};
  fits(id::predict(fir, u_all), f);
  lines.push_back(line_of("fir (" + std::string(id::to_string(fir.kernel)) + ")", f, ""));
  models.push_back(f);
  if (process_models) {
    const Eigen::VectorXd u0 = u_all.array() - fir.baseline_input, y0 = y_all.array() - fir.baseline_output;
    for (int order = 1; order <= 3; ++order) {
      id::ProcessModelOptions po;
      po.order = order;
      po.sample_time_s = fir.sample_time_s;
      po.time_index_s = fir.time_index_s;
      po.gain = fir.gain;
      const id::ProcessModel pm = id::fit_process_model(u0.head(n_est), y0.head(n_est), po);
      nlohmann::json j = {{"model", "process"}, {"order", order}, {"status", id::to_string(pm.status)}};
      if (pm.status != id::ProcessStatus::failed) {
        j["gain"] = pm.gain;
        j["time_constants_s"] = std::vector<double>(pm.time_constants_s.begin(), pm.time_constants_s.begin() + order);
        j["delay_s"] = pm.delay_s;
        fits(Eigen::VectorXd(id::simulate(pm, u0).array() + fir.baseline_output), j);
        std::ostringstream params;
        params << std::setprecision(4) << "; K " << pm.gain << ", T";
        for (int i = 0; i < order; ++i) params << ' ' << pm.time_constants_s[static_cast<std::size_t>(i)];
        params << " s, delay " << pm.delay_s << " s";
        if (pm.status != id::ProcessStatus::ok) params << " (" << pm.message << ")";
        lines.push_back(line_of("order " + std::to_string(order), j, params.str()));
      } else {
        j["message"] = pm.message;
        lines.push_back("physio fit: compare order " + std::to_string(order) + ": failed: " + pm.message);
      }
      models.push_back(j);
    }
  }
  c["models"] = models;
  return c;
}

int run(const Args& args, Io& io) {
  FitArgs a;
  try {
    a = parse_args(args);
  } catch (const UsageError& e) {
    return usage_failure(io, "fit", e.message);
  }

  std::string error;
  const auto text = read_input_file(a.csv, io.in, error);
  if (!text) return data_error(io, error);
  const signal::SessionCsv csv = signal::parse_session_csv(*text);
  if (csv.status != signal::CsvStatus::ok) return data_error(io, a.csv + ": " + csv.message);
  const signal::Channel* in = csv.find(a.input);
  const signal::Channel* out = csv.find(a.output);
  for (const auto& [ch, name] : {std::pair{in, a.input}, std::pair{out, a.output}})
    if (!ch) return data_error(io, a.csv + ": no column '" + name + "' (columns: " + csv.column_list() + ")");

  const signal::GriddedPair g = signal::grid_input_output(in->series, out->series, a.options.sample_time_s);
  if (g.status != signal::GridStatus::ok)
    return data_error(io, a.csv + ": input '" + a.input + "', output '" + a.output + "': " + g.message);
  const int n_samples = static_cast<int>(g.grid.n);
  if (n_samples < kMinSamples)
    return data_error(io, a.csv + ": only " + std::to_string(n_samples) + " samples of '" + a.output +
                              "' on the 1-s grid; fitting needs at least " + std::to_string(kMinSamples));
  const auto [lo, hi] = std::minmax_element(g.input.begin(), g.input.end());
  if (*lo == *hi) {
    std::ostringstream v;
    v << *lo;
    return data_error(io, a.csv + ": input '" + a.input + "' is constant (" + v.str() + " over all " +
                              std::to_string(n_samples) + " samples): nothing to identify");
  }

  const Eigen::VectorXd u_all = Eigen::Map<const Eigen::VectorXd>(g.input.data(), n_samples);
  const Eigen::VectorXd y_all = Eigen::Map<const Eigen::VectorXd>(g.output.data(), n_samples);
  // Estimation samples: all, or those before --validate-from.
  int n_est = n_samples;
  if (a.validate_from_s) {
    n_est = 0;
    while (n_est < n_samples && g.grid.at(static_cast<std::size_t>(n_est)) < *a.validate_from_s) ++n_est;
    if (n_est < kMinSamples || n_samples - n_est < 2)
      return data_error(io, a.csv + ": --validate-from " + std::to_string(*a.validate_from_s) + " leaves " +
                                std::to_string(n_est) + " estimation and " + std::to_string(n_samples - n_est) +
                                " validation samples (the record runs from " + std::to_string(g.grid.at(0)) + " to " +
                                std::to_string(g.grid.at(g.grid.n - 1)) + " s); need at least " +
                                std::to_string(kMinSamples) + " and 2");
  }
  const Eigen::VectorXd u = u_all.head(n_est), y = y_all.head(n_est);
  const id::FirModel m = id::fit_fir(u, y, a.options);
  if (m.status == id::FitStatus::failed) {
    std::string msg = m.message;
    for (char& c : msg)
      if (c == '\n') c = ' ';
    return data_error(io, a.csv + ": the fit failed: " + msg);
  }

  nlohmann::json model = api::model_to_json(m, {a.input, a.output}, kSoftware);
  std::vector<std::string> compare_lines;
  if (a.compare || a.validate_from_s)
    model["comparison"] = comparison(m, u_all, y_all, n_est, g.grid, a.compare, compare_lines);
  const std::string json = api::json_text(model, 2) + "\n";
  if (!write_file_atomically(a.json_out, json, io.out, error)) return data_error(io, error);
  io.err << summary(m, a) << '\n';
  for (const std::string& line : compare_lines) io.err << line << '\n';
  return kExitOk;
}

const Registration kReg{{"fit", "fit a kernel-regularised FIR model to a session CSV (input -> output)", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
