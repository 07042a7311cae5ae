// physio kinetics: the classical VO2 (or VCO2, HR) kinetics of repeated step transitions
// in one channel of a session CSV: whippr's pipeline (outlier cleaning per transition,
// 1-s interpolation, ensemble average, bin average, baseline mean, mono-exponential of
// seed eq. 2.1 with the baseline held; model/kinetics/kinetics_analysis.h). Prints the
// estimates with 95 % intervals, the outliers removed per transition and the residual SD
// on stdout (stderr when the JSON goes to stdout); --json writes them as JSON.
// Exit codes: 0 fitted, 1 bad data or a failed fit (no output file is left), 2 bad usage;
// every failure is one line on stderr.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "api/json_text.h"
#include "daemon/cli/command.h"
#include "daemon/cli/options.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/text_file.h"
#include "model/kinetics/kinetics_analysis.h"
#include "model/signal/session_csv.h"
#include "physiod_version.h"
#include "model/text/number_format.h"

namespace physiod::cli {
namespace {

namespace kin = kinetics;
using nlohmann::json;

constexpr std::string_view kName = "physio kinetics";
constexpr std::string_view kUsage =
    "--csv FILE --output COL --onsets T1,T2,... [--transition-s 360] [--pre-onset-s S]\n"
    "       [--baseline-s 120] [--phase1-s 20] [--fit-window-s 240] [--clean 0.95|local|none]\n"
    "       [--clean-k 3] [--clean-model whippr|piecewise] [--baseline-fit auto|F1,F2,...]\n"
    "       [--bin-s 5] [--bins nearest|ceiling] [--json OUT]\n"
    "  FILE is a session CSV ('-': stdin), COL the channel (e.g. vo2_ml_min), T1,... the\n"
    "  session times of the steps (s). Each transition's window is [T - pre-onset-s,\n"
    "  T + transition-s] (pre-onset-s defaults to transition-s: a square wave).\n"
    "  --clean 0.95: whippr's prediction-band cleaning at that level; local: the local mean\n"
    "  +- k SD of 5 breaths either side (k = --clean-k); none. --clean-model: the exponential\n"
    "  of the cleaning fits continued before TD (whippr) or held at the baseline (eq. 2.1).\n"
    "  --baseline-fit: the cleaning fit of each window's pre-onset phase, constant or\n"
    "  exponential (auto: exponential when it is the recovery from the previous transition).\n"
    "  --bins nearest: bins centred on their times; ceiling: (t - bin, t], whippr 0.1.4's\n"
    "  rule (its figures exactly, but TD late by (bin - 1)/2 s). OUT: JSON ('-': stdout).";

struct KineticsArgs {
  std::string csv;
  std::string output;
  std::string json_out;
  bool pre_onset_given = false;
  kin::KineticsOptions options;
};

double seconds_option(const ParsedOption& opt) {
  const double v = number_value(opt, "a number of seconds >= 0");
  if (v < 0.0) bad_value(opt, "a number of seconds >= 0");
  return v;
}

constexpr OptionSpec kOptions[] = {
    {"--csv"},      {"--output"},       {"--onsets"}, {"--transition-s"}, {"--pre-onset-s"},  {"--baseline-s"},
    {"--phase1-s"}, {"--fit-window-s"}, {"--clean"},  {"--clean-k"},      {"--clean-model"}, {"--baseline-fit"},
    {"--bin-s"},    {"--bins"},         {"--json"}};

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> parts;
  std::size_t from = 0;
  while (true) {
    const std::size_t comma = s.find(',', from);
    parts.push_back(s.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) return parts;
    from = comma + 1;
  }
}

KineticsArgs parse_args(const Args& args) {
  KineticsArgs a;
  kin::KineticsOptions& o = a.options;
  bool have_onsets = false;
  for (const ParsedOption& opt : parse_options(args, kOptions).options) {
    const std::string& value = opt.value;
    if (opt.name == "--csv") {
      a.csv = value;
    } else if (opt.name == "--output") {
      a.output = value;
    } else if (opt.name == "--json") {
      a.json_out = value;
    } else if (opt.name == "--onsets") {
      o.onsets_s.clear();
      for (const std::string& part : split_commas(value)) {
        const auto t = to_double(part);
        if (!t) bad_value(opt, "increasing times in s, e.g. 360,1080,1800");
        o.onsets_s.push_back(*t);
      }
      have_onsets = true;
    } else if (opt.name == "--transition-s") {
      o.transition_s = seconds_option(opt);
    } else if (opt.name == "--pre-onset-s") {
      o.pre_onset_s = seconds_option(opt);
      a.pre_onset_given = true;
    } else if (opt.name == "--baseline-s") {
      o.baseline_s = seconds_option(opt);
    } else if (opt.name == "--phase1-s") {
      o.phase1_s = seconds_option(opt);
    } else if (opt.name == "--fit-window-s") {
      o.fit_window_s = seconds_option(opt);
    } else if (opt.name == "--bin-s") {
      o.bin_s = seconds_option(opt);
    } else if (opt.name == "--clean") {
      if (value == "none") {
        o.cleaning = kin::CleaningMethod::none;
      } else if (value == "local") {
        o.cleaning = kin::CleaningMethod::local_sd;
      } else {
        const auto level = to_double(value);
        if (!level || !(*level > 0.0 && *level < 1.0))
          bad_value(opt, "a level in (0, 1), local or none");
        o.cleaning = kin::CleaningMethod::prediction_band;
        o.cleaning_level = *level;
      }
    } else if (opt.name == "--clean-k") {
      const auto k = to_double(value);
      if (!k || !(*k > 0.0)) bad_value(opt, "a number > 0");
      o.local_sd.k_sd = *k;
    } else if (opt.name == "--clean-model") {
      if (value != "whippr" && value != "piecewise")
        bad_value(opt, "whippr|piecewise");
      o.cleaning_hold_before_delay = value == "piecewise";
    } else if (opt.name == "--baseline-fit") {
      o.baseline_models.clear();
      if (value != "auto")
        for (const std::string& part : split_commas(value)) {
          if (part == "constant") o.baseline_models.push_back(kin::BaselineModel::constant);
          else if (part == "exponential") o.baseline_models.push_back(kin::BaselineModel::exponential);
          else bad_value(opt, "auto or constant|exponential per onset");
        }
    } else if (opt.name == "--bins") {
      if (value == "ceiling") o.bin_rule = signal::BinRule::ceiling;
      else if (value == "nearest") o.bin_rule = signal::BinRule::nearest;
      else bad_value(opt, "ceiling|nearest");
    }
  }
  if (a.csv.empty()) throw UsageError{"--csv FILE is required"};
  if (a.output.empty()) throw UsageError{"--output COL is required"};
  if (!have_onsets) throw UsageError{"--onsets T1,T2,... is required"};
  if (!a.pre_onset_given) o.pre_onset_s = o.transition_s;
  if (const std::string problem = kin::check_kinetics_options(o); !problem.empty()) throw UsageError{problem};
  return a;
}

std::string onsets_text(const std::vector<double>& onsets) {
  std::string s;
  for (double t : onsets) s += (s.empty() ? "" : ", ") + text::significant(t);
  return s;
}

std::string report(const kin::KineticsAnalysis& r, const KineticsArgs& a) {
  const kin::KineticsOptions& o = a.options;
  std::ostringstream s;
  s << kName << ": '" << a.output << "' in " << a.csv << ", " << o.onsets_s.size() << " transition"
    << (o.onsets_s.size() == 1 ? "" : "s") << " (onsets " << onsets_text(o.onsets_s) << " s), cleaning "
    << kin::to_string(o.cleaning);
  if (o.cleaning == kin::CleaningMethod::prediction_band) s << " at " << text::significant(o.cleaning_level);
  if (o.cleaning == kin::CleaningMethod::local_sd) s << " (k = " << text::significant(o.local_sd.k_sd) << ")";
  s << '\n';
  for (std::size_t i = 0; i < r.transitions.size(); ++i) {
    const kin::TransitionReport& t = r.transitions[i];
    s << "  transition " << i + 1 << " at " << text::significant(t.onset_s) << " s: " << t.breaths << " breaths, "
      << t.removed.size() << " removed";
    if (o.cleaning == kin::CleaningMethod::prediction_band) s << " (baseline phase fitted " << kin::to_string(t.baseline_model) << ")";
    if (!t.note.empty()) s << "; note: " << t.note;
    s << '\n';
  }
  s << "  ensemble on 1 s from -" << text::significant(o.pre_onset_s) << " to " << text::significant(o.transition_s) << " s, "
    << text::significant(o.bin_s) << "-s bins (" << (o.bin_rule == signal::BinRule::ceiling ? "ceiling" : "nearest")
    << "); baseline over " << r.baseline.n_points << " bins in -" << text::significant(o.baseline_s)
    << " to 0 s, fit over " << r.fit.n_points << " bins in " << text::significant(o.phase1_s) << " to " << text::significant(o.fit_window_s)
    << " s\n";
  const auto row = [&](const char* term, const kin::ParameterEstimate& e) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-14s %10.2f %8.2f   %.2f to %.2f\n", term, e.estimate, e.se, e.lower, e.upper);
    s << line;
  };
  s << "  term             estimate       SE   95 % interval\n";
  row("baseline", r.baseline.mean);
  row("amplitude", r.fit.amplitude);
  row("TD (s)", r.fit.td_s);
  row("tau (s)", r.fit.tau_s);
  s << "  residual SD " << text::fixed(r.fit.residual_sd, 2) << " on " << r.fit.df << " degrees of freedom; mean response time TD + tau = "
    << text::fixed(r.fit.td_s.estimate + r.fit.tau_s.estimate, 2) << " s\n";
  return s.str();
}

json estimate_json(const kin::ParameterEstimate& e) {
  return {{"estimate", e.estimate}, {"se", e.se}, {"ci95", {e.lower, e.upper}}};
}

json to_json(const kin::KineticsAnalysis& r, const KineticsArgs& a) {
  const kin::KineticsOptions& o = a.options;
  json j;
  j["kind"] = "mono_exponential_kinetics";
  j["model"] = "y = baseline + amplitude (1 - exp(-(t - td_s) / tau_s)) for t >= td_s, baseline before; t in s from the onset";
  j["output"] = a.output;
  j["baseline"] = estimate_json(r.baseline.mean);
  j["baseline"]["df"] = r.baseline.df;
  j["baseline"]["n_bins"] = r.baseline.n_points;
  j["amplitude"] = estimate_json(r.fit.amplitude);
  j["td_s"] = estimate_json(r.fit.td_s);
  j["tau_s"] = estimate_json(r.fit.tau_s);
  j["mrt_s"] = r.fit.td_s.estimate + r.fit.tau_s.estimate;
  j["residual_sd"] = r.fit.residual_sd;
  j["df"] = r.fit.df;
  j["rss"] = r.fit.rss;
  j["n_bins"] = r.fit.n_points;
  j["iterations"] = r.fit.iterations;
  json removed = json::array(), transitions = json::array();
  for (const kin::TransitionReport& t : r.transitions) {
    removed.push_back(t.removed.size());
    json times = json::array();
    for (const signal::RemovedBreath& b : t.removed) times.push_back(b.t_s);
    json tj = {{"onset_s", t.onset_s}, {"breaths", t.breaths}, {"removed", t.removed.size()}, {"removed_t_s", times}};
    if (o.cleaning == kin::CleaningMethod::prediction_band) tj["baseline_fit"] = kin::to_string(t.baseline_model);
    if (!t.note.empty()) tj["note"] = t.note;
    transitions.push_back(tj);
  }
  j["outliers_removed"] = removed;
  j["transitions"] = transitions;
  j["options"] = {{"onsets_s", o.onsets_s},
                  {"pre_onset_s", o.pre_onset_s},
                  {"transition_s", o.transition_s},
                  {"baseline_s", o.baseline_s},
                  {"phase1_s", o.phase1_s},
                  {"fit_window_s", o.fit_window_s},
                  {"cleaning", kin::to_string(o.cleaning)},
                  {"cleaning_level", o.cleaning_level},
                  {"cleaning_model", o.cleaning_hold_before_delay ? "piecewise" : "whippr"},
                  {"bin_s", o.bin_s},
                  {"bins", o.bin_rule == signal::BinRule::ceiling ? "ceiling" : "nearest"}};
  j["bins"] = {{"t_s", r.bins.t_s}, {"value", r.bins.value}};
  j["software"] = kSoftware;
  return j;
}

int data_error(Io& io, const std::string& message) { return report_failure(io, kName, message); }

int run(const Args& args, Io& io) {
  KineticsArgs a;
  try {
    a = parse_args(args);
  } catch (const UsageError& e) {
    return usage_failure(io, "kinetics", e.message);
  }

  std::string error;
  const auto text = read_input_file(a.csv, io.in, error);
  if (!text) return data_error(io, error);
  const signal::SessionCsv csv = signal::parse_session_csv(*text);
  if (csv.status != signal::CsvStatus::ok) return data_error(io, a.csv + ": " + csv.message);
  const signal::Channel* channel = csv.find(a.output);
  if (!channel)
    return data_error(io, a.csv + ": no column '" + a.output + "' (columns: " + csv.column_list() + ")");
  if (channel->series.t_s.empty()) return data_error(io, a.csv + ": column '" + a.output + "' has no values");

  const kin::KineticsAnalysis r = kin::analyse_kinetics(channel->series, a.options);
  if (r.status != kin::KineticsStatus::ok) return data_error(io, a.csv + ": '" + a.output + "': " + r.message);

  const std::string summary = report(r, a);
  if (!a.json_out.empty()) {
    if (!write_file_atomically(a.json_out, api::json_text(to_json(r, a), 2) + "\n", io.out, error)) return data_error(io, error);
  }
  (a.json_out == "-" ? io.err : io.out) << summary << std::flush;
  return kExitOk;
}

const Registration kReg{{"kinetics", "mono-exponential kinetics (TD, tau) of repeated step transitions, whippr's pipeline",
                         kUsage, run}};

}  // namespace
}  // namespace physiod::cli
