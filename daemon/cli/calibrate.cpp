// physio calibrate: field calibration of the IMU's accelerometer or magnetometer from a
// recorded CSV (METHOD.md section 1; model/calibration/calibrate.h), written as the
// Calibration JSON of DESIGN.md.
//
// Input: a header row and rows t,ax,ay,az,mx,my,mz[,gx,gy,gz] (parsed by the session CSV
// parser, model/signal/session_csv.h; every row whole). Two kinds of file:
//  - pose means: one row per static pose (the guided procedure's output, or a hand-made
//    table); t is only an order;
//  - a slow continuous tumble at the sensor rate, from which the still moments are picked
//    (model/calibration/stillness.h) and averaged.
// --input poses|tumble says which; auto (the default) takes a file of at most
// kMaxPoseRows rows as pose means (no 12-pose procedure has more), a longer one as a
// tumble. Raw values are taken as they come (counts, g, uT, Gauss): --raw-units names them
// for the output (and lets the acceptance check compare a physical raw field with the
// reference); gyro columns, used only for stillness, are in rad/s.
//
// Reference: --lat/--lon[/--alt-m/--date] gives the WMM2025 field and WGS-84 normal
// gravity there (model/geomag); --field-uT/--inclination-deg states the field instead (g
// then 9.80665 m/s^2, or --g-mps2). A magnetometer I-Calibration needs the calibrated
// accelerometer: --accel-cal ACCEL.json (a previous `physio calibrate --sensor accel`),
// or, without it, the accelerometer is calibrated first from the same file (accel9) and
// that calibration is included in the output as "accel_calibration".
//
// Exit codes: 0 a calibration that passed the acceptance bounds; 1 bad data, a refused
// calibration (nothing written) or one that failed acceptance (written, with the reasons
// on stderr); 2 bad usage. Every failure is one line on stderr.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "api/calibration_json.h"
#include "api/calibration_reference.h"
#include "api/json_text.h"
#include "daemon/cli/command.h"
#include "daemon/cli/options.h"
#include "daemon/cli/text_file.h"
#include "model/calibration/calibrate.h"
#include "model/calibration/stillness.h"
#include "model/signal/session_csv.h"
#include "physiod_version.h"
#include "model/common/units.h"

namespace physiod::cli {
namespace {

namespace cal = calibration;

constexpr std::string_view kName = "physio calibrate";
constexpr std::string_view kUsage =
    "--csv FILE --sensor accel|mag [--method METHOD] [--accel-cal ACCEL.json]\n"
    "  (--lat DEG --lon DEG [--alt-m M] [--date YYYY-MM-DD] | --field-uT F --inclination-deg I [--g-mps2 G])\n"
    "  [--input auto|poses|tumble] [--raw-units NAME] [--json OUT]\n"
    "  FILE ('-': stdin): rows t,ax,ay,az,mx,my,mz[,gx,gy,gz]: static pose means, or a slow\n"
    "  continuous tumble (still moments are picked); raw units as they come (--raw-units\n"
    "  names them, default 'raw'); gyro in rad/s.\n"
    "  METHOD: accel: accel6|accel9|ellipsoid9|auto (default accel9; auto: accel9, or\n"
    "                accel6 when the poses cannot determine accel9);\n"
    "          mag: mcal6|ellipsoid9|ical6|ical9|ical12|combined|auto (default auto).\n"
    "  The reference field comes from WMM2025 at --lat/--lon/--alt-m on --date (default\n"
    "  today) or is given; the accelerometer needs only g (normal gravity at --lat, or 9.80665).\n"
    "  Writes the calibration JSON (v_cal = G*v_raw + o, with its quality) to OUT (default\n"
    "  '-': stdout).";

constexpr std::size_t kMaxPoseRows = 50;

enum class InputKind { automatic, poses, tumble };

struct CalibrateArgs {
  std::string csv;
  std::string json_out = "-";
  cal::Sensor sensor = cal::Sensor::mag;
  bool sensor_given = false;
  std::string method = "auto";
  std::optional<std::string> accel_cal;
  api::ReferenceRequest reference;
  InputKind input = InputKind::automatic;
  std::string raw_units = "raw";
};

double number_option(const ParsedOption& opt, double lo, double hi, std::string_view what) {
  const double v = number_value(opt, what);
  if (v < lo || v > hi) bad_value(opt, what);
  return v;
}

constexpr OptionSpec kOptions[] = {
    {"--csv"},  {"--json"},     {"--sensor"},          {"--method"}, {"--accel-cal"}, {"--lat"},      {"--lon"},
    {"--alt-m"}, {"--date"}, {"--field-uT"}, {"--inclination-deg"}, {"--g-mps2"},   {"--input"}, {"--raw-units"}};

CalibrateArgs parse_args(const Args& args) {
  CalibrateArgs a;
  bool method_given = false;
  for (const ParsedOption& opt : parse_options(args, kOptions).options) {
    const std::string& value = opt.value;
    if (opt.name == "--csv") a.csv = value;
    else if (opt.name == "--json") a.json_out = value;
    else if (opt.name == "--sensor") {
      if (value == "accel") a.sensor = cal::Sensor::accel;
      else if (value == "mag") a.sensor = cal::Sensor::mag;
      else bad_value(opt, "accel or mag");
      a.sensor_given = true;
    } else if (opt.name == "--method") {
      a.method = value;
      method_given = true;
    } else if (opt.name == "--accel-cal") a.accel_cal = value;
    else if (opt.name == "--lat") a.reference.lat_deg = number_option(opt, -90, 90, "degrees in [-90, 90]");
    else if (opt.name == "--lon") a.reference.lon_deg = number_option(opt, -360, 360, "degrees in [-360, 360]");
    else if (opt.name == "--alt-m") a.reference.alt_m = number_option(opt, -1000, 850000, "metres in [-1000, 850000]");
    else if (opt.name == "--date") a.reference.date = value;
    else if (opt.name == "--field-uT") a.reference.field_uT = number_option(opt, 1, 100, "microtesla in [1, 100]");
    else if (opt.name == "--inclination-deg") a.reference.inclination_deg = number_option(opt, -90, 90, "degrees in [-90, 90]");
    else if (opt.name == "--g-mps2") a.reference.g_mps2 = number_option(opt, 9.7, 9.9, "m/s^2 in [9.7, 9.9]");
    else if (opt.name == "--input") {
      if (value == "auto") a.input = InputKind::automatic;
      else if (value == "poses") a.input = InputKind::poses;
      else if (value == "tumble") a.input = InputKind::tumble;
      else bad_value(opt, "auto, poses or tumble");
    } else if (opt.name == "--raw-units") a.raw_units = value;
  }
  if (a.csv.empty()) throw UsageError{"--csv FILE is required"};
  if (!a.sensor_given) throw UsageError{"--sensor accel|mag is required"};
  if (!method_given && a.sensor == cal::Sensor::accel) a.method = "accel9";
  const std::string inconsistent = api::reference_request_error(
      a.reference, {"--lat", "--lon", "--alt-m", "--date", "--field-uT", "--inclination-deg", "--g-mps2"});
  if (!inconsistent.empty()) throw UsageError{inconsistent};
  if (a.sensor == cal::Sensor::mag && !a.reference.lat_deg && !a.reference.field_uT)
    throw UsageError{"a magnetometer calibration needs the local field: --lat/--lon or --field-uT/--inclination-deg"};
  if (a.accel_cal && a.sensor == cal::Sensor::accel) throw UsageError{"--accel-cal is for --sensor mag"};
  return a;
}

// The method words of `physio calibrate`: nullopt = auto.
std::optional<cal::Method> method_of(const std::string& word, cal::Sensor s) {
  if (word == "auto") return std::nullopt;
  static const std::array<cal::Method, 7> kAll = {cal::Method::magnitude6, cal::Method::magnitude9,
                                                  cal::Method::ellipsoid9, cal::Method::ical6,
                                                  cal::Method::ical9,      cal::Method::ical12,
                                                  cal::Method::combined};
  for (const cal::Method m : kAll) {
    const bool allowed = s == cal::Sensor::accel
                             ? (m == cal::Method::magnitude6 || m == cal::Method::magnitude9 || m == cal::Method::ellipsoid9)
                             : m != cal::Method::magnitude9;
    if (allowed && word == cal::method_name(m, s)) return m;
  }
  throw UsageError{"bad value '" + word + "' for --method (want " +
                   (s == cal::Sensor::accel ? std::string("accel6, accel9, ellipsoid9 or auto")
                                            : std::string("mcal6, ellipsoid9, ical6, ical9, ical12, combined or auto")) +
                   ")"};
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

struct Samples {
  std::vector<cal::RawSample> rows;
  bool has_gyro = false;
  std::string error;
};

Samples read_samples(const signal::SessionCsv& csv) {
  static const std::array<std::string_view, 6> kRequired = {"ax", "ay", "az", "mx", "my", "mz"};
  static const std::array<std::string_view, 3> kGyro = {"gx", "gy", "gz"};
  Samples out;
  std::array<const signal::Channel*, 9> col{};
  for (std::size_t k = 0; k < kRequired.size(); ++k) {
    col[k] = csv.find(kRequired[k]);
    if (!col[k])
      return {{}, false, "no column '" + std::string(kRequired[k]) + "' (columns: t, " + csv.column_list() +
                             "; want t,ax,ay,az,mx,my,mz[,gx,gy,gz])"};
  }
  int gyro_columns = 0;
  for (std::size_t k = 0; k < kGyro.size(); ++k) {
    col[6 + k] = csv.find(kGyro[k]);
    gyro_columns += col[6 + k] != nullptr;
  }
  if (gyro_columns != 0 && gyro_columns != 3) return {{}, false, "give all three gyro columns gx,gy,gz or none"};
  out.has_gyro = gyro_columns == 3;
  const std::size_t used = out.has_gyro ? 9 : 6;
  for (std::size_t k = 0; k < used; ++k)
    if (col[k]->series.t_s.size() != csv.rows)
      return {{}, false, "column '" + col[k]->name + "' has " + std::to_string(csv.rows - col[k]->series.t_s.size()) +
                             " empty cells: every row must hold a whole sample"};
  out.rows.resize(csv.rows);
  for (std::size_t i = 0; i < csv.rows; ++i) {
    cal::RawSample& s = out.rows[i];
    s.t_s = col[0]->series.t_s[i];
    for (int k = 0; k < 3; ++k) {
      s.accel(k) = col[static_cast<std::size_t>(k)]->series.value[i];
      s.mag(k) = col[static_cast<std::size_t>(k + 3)]->series.value[i];
      s.gyro(k) = out.has_gyro ? col[static_cast<std::size_t>(k + 6)]->series.value[i] : 0.0;
    }
    s.has_gyro = out.has_gyro;
  }
  return out;
}

std::vector<cal::Observation> observations_of(const Samples& s, bool tumble) {
  if (tumble) return cal::find_still_moments(s.rows, {});
  std::vector<cal::Observation> obs(s.rows.size());
  for (std::size_t i = 0; i < s.rows.size(); ++i) obs[i] = {s.rows[i].accel, s.rows[i].mag, s.rows[i].gyro};
  return obs;
}

int data_error(Io& io, const std::string& message) { return report_failure(io, kName, message); }

// Why a tumble gave too few still moments, when its poses were held too briefly: the
// still stretches a relaxed search finds (kShortHold_s windows and holds), the longest,
// and how long a pose must be held to count.
constexpr double kShortHold_s = 0.2;  // ten samples at 50 Hz: shorter is a pause, not a pose
std::string short_holds_hint(const Samples& s) {
  const cal::StillnessOptions normal;
  cal::StillnessOptions relaxed = normal;
  relaxed.window_s = kShortHold_s;
  relaxed.hold_s = kShortHold_s;
  const std::vector<cal::StillSegment> short_ones = cal::find_still_segments(s.rows, relaxed);
  double longest_s = 0.0;
  for (const cal::StillSegment& g : short_ones) longest_s = std::max(longest_s, g.t_end_s - g.t_start_s);
  if (short_ones.empty())
    return "; the recording has no still stretch of " + fixed(kShortHold_s, 1) + " s or more (--input poses takes every "
           "row as an observation)";
  return "; the recording has " + std::to_string(short_ones.size()) + " still stretches of " + fixed(kShortHold_s, 1) +
         " s or more, the longest " + fixed(longest_s, 1) + " s, but a pose counts only when held still for " +
         fixed(normal.hold_s, 1) + " s (judged over " + fixed(normal.window_s, 1) +
         "-s windows); hold each pose longer, or give pose means with --input poses (every row an observation)";
}

bool refused(cal::Status s) { return s != cal::Status::ok && s != cal::Status::fallback; }

std::string percent(double fraction) { return fixed(100.0 * fraction, 2) + " %"; }

int run(const Args& args, Io& io) {
  CalibrateArgs a;
  std::optional<cal::Method> method;
  try {
    a = parse_args(args);
    method = method_of(a.method, a.sensor);
  } catch (const UsageError& e) {
    return usage_failure(io, "calibrate", e.message);
  }
  const auto reference = api::reference_of(a.reference, api::today_utc_date());
  if (const std::string* error = std::get_if<std::string>(&reference)) return data_error(io, *error);
  const api::CalibrationReference& ref = std::get<api::CalibrationReference>(reference);

  std::string error;
  const auto text = read_input_file(a.csv, io.in, error);
  if (!text) return data_error(io, error);
  const signal::SessionCsv csv = signal::parse_session_csv(*text);
  if (csv.status != signal::CsvStatus::ok) return data_error(io, a.csv + ": " + csv.message);
  const Samples samples = read_samples(csv);
  if (!samples.error.empty()) return data_error(io, a.csv + ": " + samples.error);
  const bool tumble = a.input == InputKind::tumble || (a.input == InputKind::automatic && csv.rows > kMaxPoseRows);
  const std::vector<cal::Observation> obs = observations_of(samples, tumble);
  std::ostringstream summary;
  summary << kName << ": " << a.csv << ": " << csv.rows << (tumble ? " samples, " : " pose rows, ") << obs.size()
          << (tumble ? " still moments" : " observations");

  cal::CalibrateOptions options;
  options.raw_units = a.raw_units;
  nlohmann::ordered_json accel_json;
  cal::Calibration accel;  // identity: used only by the I-Calibrations
  if (a.sensor == cal::Sensor::mag && method != cal::Method::magnitude6 && method != cal::Method::ellipsoid9) {
    if (a.accel_cal) {
      const auto accel_text = read_input_file(*a.accel_cal, io.in, error);
      if (!accel_text) return data_error(io, error);
      const api::CalibrationJson parsed = api::parse_calibration_json(*accel_text);
      if (!parsed.ok) return data_error(io, *a.accel_cal + ": " + parsed.message);
      if (parsed.calibration.sensor != cal::Sensor::accel)
        return data_error(io, *a.accel_cal + ": is a magnetometer calibration; --accel-cal wants the accelerometer's");
      accel = parsed.calibration;
      summary << "; accelerometer from " << *a.accel_cal;
    } else {
      const cal::CalibrationResult ar =
          cal::calibrate_accelerometer(obs, ref.values, cal::Method::magnitude9, options);
      if (refused(ar.status))
        return data_error(io, "the accelerometer calibration the I-Calibration needs failed: " + ar.message +
                                  (tumble && ar.status == cal::Status::too_few_observations ? short_holds_hint(samples)
                                                                                           : std::string()));
      accel = ar.calibration;
      accel_json = api::calibration_to_json(ar, ref, obs.size(), kSoftware);
      summary << "; accelerometer calibrated first (accel9, magnitude SD " << percent(ar.quality.after.sd) << ")";
    }
  }

  cal::CalibrationResult r;
  if (a.sensor == cal::Sensor::accel) {
    r = method ? cal::calibrate_accelerometer(obs, ref.values, *method, options)
               : cal::calibrate_accelerometer_auto(obs, ref.values, options);
  } else {
    r = cal::calibrate_magnetometer(obs, accel, ref.values, method, nullptr, options);
  }
  if (refused(r.status))
    return data_error(io, a.csv + ": " + r.message +
                              (tumble && r.status == cal::Status::too_few_observations ? short_holds_hint(samples)
                                                                                       : std::string()));

  nlohmann::ordered_json j = api::calibration_to_json(r, ref, obs.size(), kSoftware);
  if (!accel_json.is_null()) j["accel_calibration"] = std::move(accel_json);
  if (!write_file_atomically(a.json_out, api::json_text(j, 2) + "\n", io.out, error)) return data_error(io, error);

  summary << "; " << cal::method_name(r.calibration.method, r.calibration.sensor) << ": normalised magnitude SD "
          << percent(r.quality.before.sd) << " -> " << percent(r.quality.after.sd);
  if (r.calibration.sensor == cal::Sensor::mag)
    summary << ", inclination error rms " << fixed(r.quality.inclination_error_rms_deg, 2) << " deg";
  if (r.status == cal::Status::fallback) summary << " (" << r.message << ")";
  io.err << summary.str() << '\n';
  if (!r.quality.accepted) {
    for (const std::string& f : r.quality.failures) io.err << kName << ": not accepted: " << f << '\n';
    return kExitFailure;
  }
  return kExitOk;
}

const Registration kReg{{"calibrate", "field calibration of the IMU's accelerometer or magnetometer (WMM2025 reference)",
                         kUsage, run}};

}  // namespace
}  // namespace physiod::cli
