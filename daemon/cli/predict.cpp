// physio predict: the output a fitted FIR model (model JSON of `physio fit`) predicts for
// the input channel of a session CSV, on the model's grid (1 s), as a session CSV:
// t, the input, `<output>_predicted`, and the measured output when --output is given,
// in which case the fit ratio (seed eq. 4.12) goes to stderr. With --output the grid is
// the one `physio fit` uses (first time both channels have a value to the last output
// sample), so predicting the estimation file reproduces the model's "fit" figure;
// without it the grid runs from the input's first event to the last row of the file.
// Exit codes: 0 ok, 1 bad data or model, 2 bad usage; every failure is one line on stderr.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "api/model_json.h"
#include "daemon/cli/command.h"
#include "daemon/cli/options.h"
#include "daemon/cli/text_file.h"
#include "model/identification/fir.h"
#include "model/signal/session_csv.h"

namespace physiod::cli {
namespace {

namespace id = identification;

constexpr std::string_view kName = "physio predict";
constexpr std::string_view kUsage =
    "--model MODEL.json --csv FILE [--input COL] [--output COL] [-o OUT.csv]\n"
    "  --input defaults to the model's input; the CSV goes to OUT.csv (default '-': stdout);\n"
    "  with --output the measured output is added and the fit ratio printed on stderr.";

struct PredictArgs {
  std::string model;
  std::string csv;
  std::string input;
  std::string output;
  std::string out = "-";
};

constexpr OptionSpec kOptions[] = {{"--model"}, {"--csv"}, {"--input"}, {"--output"}, {"-o"}, {"--out"}};

PredictArgs parse_args(const Args& args) {
  PredictArgs a;
  for (const ParsedOption& opt : parse_options(args, kOptions).options) {
    const std::string& value = opt.value;
    if (value.empty()) throw UsageError{"option " + std::string(opt.name) + " needs a non-empty value"};
    if (opt.name == "--model") a.model = value;
    else if (opt.name == "--csv") a.csv = value;
    else if (opt.name == "--input") a.input = value;
    else if (opt.name == "--output") a.output = value;
    else if (opt.name == "-o" || opt.name == "--out") a.out = value;
  }
  if (a.model.empty()) throw UsageError{"--model MODEL.json is required"};
  if (a.csv.empty()) throw UsageError{"--csv FILE is required"};
  if (a.model == "-" && a.csv == "-") throw UsageError{"the model and the CSV cannot both come from stdin"};
  return a;
}

int data_error(Io& io, const std::string& message) { return report_failure(io, kName, message); }

int run(const Args& args, Io& io) {
  PredictArgs a;
  try {
    a = parse_args(args);
  } catch (const UsageError& e) {
    return usage_failure(io, "predict", e.message);
  }

  std::string error;
  const auto model_text = read_input_file(a.model, io.in, error);
  if (!model_text) return data_error(io, error);
  const api::ModelJson mj = api::parse_model_json(*model_text);
  if (mj.status != api::ModelJsonStatus::ok) return data_error(io, a.model + ": " + mj.message);
  const id::FirModel& m = mj.model;
  if (m.status == id::FitStatus::failed) return data_error(io, a.model + ": the model is a failed fit: " + m.message);
  if (a.input.empty()) a.input = mj.channels.input;

  const auto csv_text = read_input_file(a.csv, io.in, error);
  if (!csv_text) return data_error(io, error);
  const signal::SessionCsv csv = signal::parse_session_csv(*csv_text);
  if (csv.status != signal::CsvStatus::ok) return data_error(io, a.csv + ": " + csv.message);
  const signal::Channel* in = csv.find(a.input);
  if (!in) return data_error(io, a.csv + ": no column '" + a.input + "' (columns: " + csv.column_list() + ")");
  const signal::Channel* measured = nullptr;
  if (!a.output.empty()) {
    measured = csv.find(a.output);
    if (!measured)
      return data_error(io, a.csv + ": no column '" + a.output + "' (columns: " + csv.column_list() + ")");
  }

  const signal::GriddedPair g = measured ? signal::grid_input_output(in->series, measured->series, m.sample_time_s)
                                         : signal::grid_input(in->series, csv.t_last_s, m.sample_time_s);
  if (g.status != signal::GridStatus::ok) return data_error(io, a.csv + ": input '" + a.input + "': " + g.message);
  const Eigen::Index n = static_cast<Eigen::Index>(g.grid.n);
  const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(g.input.data(), n);
  const Eigen::VectorXd y_hat = id::predict(m, u);

  std::vector<double> t(g.grid.n);
  for (std::size_t k = 0; k < g.grid.n; ++k) t[k] = g.grid.at(k);
  const std::string output_name = a.output.empty() ? mj.channels.output : a.output;
  std::vector<signal::Channel> columns{
      {a.input, {t, g.input}},
      {output_name + "_predicted", {t, std::vector<double>(y_hat.data(), y_hat.data() + y_hat.size())}},
  };
  if (measured) columns.push_back({a.output, {t, g.output}});
  const signal::CsvText text = signal::format_session_csv(columns);
  if (text.status != signal::CsvStatus::ok) return data_error(io, "cannot format the prediction: " + text.message);

  if (!write_file_atomically(a.out, text.text, io.out, error)) return data_error(io, error);
  if (measured) {
    const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(g.output.data(), n);
    const double fit = id::fit_ratio(y_hat, y);
    std::ostringstream s;
    s << kName << ": fit " << std::setprecision(10) << fit << " (" << std::fixed << std::setprecision(1)
      << 100.0 * fit << " %) of '" << a.output << "' over " << n << " samples (t = " << std::defaultfloat
      << std::setprecision(6) << g.grid.t0_s << " to " << g.grid.at(g.grid.n - 1) << " s)";
    io.err << s.str() << '\n';
  }
  return kExitOk;
}

const Registration kReg{{"predict", "predict an output from a session CSV's input with a fitted model", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
