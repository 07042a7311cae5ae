// physio phase: the stair phase detector (model/phase/phase_detector.h, METHOD.md
// section 3) offline on a recorded IMU CSV. Prints every stride and the phase segments as
// JSON, and a one-line summary on stderr.
//
// Input: a header row and one row per sample, parsed by the session CSV parser
// (model/signal/session_csv.h). Columns t,ax,ay,az,gx,gy,gz[,mx,my,mz]: t in s, the
// accelerometer in m/s^2 and the gyroscope in rad/s (--units si, the default) or in g and
// deg/s (--units g,dps); the magnetometer is optional and unused. The column names of x-io
// Technologies' CSV files are mapped to them, and their units are taken from the names
// (whatever --units says):
//   Time (s) -> t;  Gyroscope X|Y|Z (deg/s) -> gx|gy|gz;  Accelerometer X|Y|Z (g) -> ax|ay|az;
//   Magnetometer X|Y|Z (uT) -> mx|my|mz.
// --columns T,AX,AY,AZ,GX,GY,GZ names other columns instead (in --units units).
// A row that repeats the previous row exactly (a logger writing one sample twice, as the
// x-io recordings do a few hundred times) is dropped and counted in the summary; two
// different rows at one time are refused.
// Exit codes: 0 done, 1 bad data (unreadable, a missing column, a non-numeric cell, time
// going backwards, too few samples), 2 bad usage; every failure is one line on stderr.
#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "api/json_text.h"
#include "daemon/cli/command.h"
#include "daemon/cli/options.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/text_file.h"
#include "model/phase/phase_detector.h"
#include "model/signal/session_csv.h"

namespace physiod::cli {
namespace {

namespace ph = phase;

constexpr std::string_view kName = "physio phase";
constexpr std::string_view kUsage =
    "--csv FILE [--rate HZ] [--units si|g,dps] [--columns T,AX,AY,AZ,GX,GY,GZ] [--mount auto|foot|shank]\n"
    "  [--json OUT]\n"
    "  FILE ('-': stdin) has columns t,ax,ay,az,gx,gy,gz[,mx,my,mz]: m/s^2 and rad/s (--units si,\n"
    "  the default) or g and deg/s (--units g,dps). x-io CSV names (Time (s), Gyroscope X (deg/s),\n"
    "  Accelerometer X (g), Magnetometer X (uT), ...) are mapped, with the units they name.\n"
    "  --columns names the time, accelerometer and gyroscope columns to use instead.\n"
    "  --rate: the nominal sample rate (default: 1 / the median time step; at least 40 Hz).\n"
    "  --mount: where the sensor is (default auto: found from the data); foot: stance by\n"
    "  stillness, shank: by the gait events of the leg's rotation; a mount given is used and\n"
    "  checked against the one found.\n"
    "  Writes {\"strides\":[{start,end,dz_m,length_m,class,stance_rate_rads}],\"phases\":[{start,end,phase}],\n"
    "  \"mount\":{given,found},\"axis\":{sensor,share,up,axis_up_deg}} to OUT (default '-': stdout);\n"
    "  times in the file's t; the axis is the leg's main rotation axis in the sensor frame.";

constexpr double kG = 9.80665;  // m/s^2 per g (standard gravity)
constexpr double kMinDurationS = 1.0;
constexpr std::size_t kMinSamples = 10;
const std::array<std::string, 7> kRequired = {"t", "ax", "ay", "az", "gx", "gy", "gz"};

struct PhaseArgs {
  std::string csv;
  std::string json_out = "-";
  std::optional<double> rate_hz;
  bool g_dps = false;
  std::vector<std::string> columns;  // --columns, in kRequired order
  ph::Mount mount = ph::Mount::automatic;
};

constexpr OptionSpec kOptions[] = {{"--csv"}, {"--rate"}, {"--units"}, {"--json"}, {"--columns"}, {"--mount"}};

PhaseArgs parse_args(const Args& args) {
  PhaseArgs a;
  for (const ParsedOption& opt : parse_options(args, kOptions).options) {
    const std::string& value = opt.value;
    if (opt.name == "--csv") {
      a.csv = value;
    } else if (opt.name == "--json") {
      a.json_out = value;
    } else if (opt.name == "--rate") {
      const auto r = to_double(value);
      if (!r || *r < 1.0 || *r > 10000.0) bad_value(opt, "Hz in [1, 10000]");
      a.rate_hz = *r;
    } else if (opt.name == "--units") {
      if (value == "si") a.g_dps = false;
      else if (value == "g,dps") a.g_dps = true;
      else bad_value(opt, "si or g,dps");
    } else if (opt.name == "--mount") {
      const auto m = ph::parse_mount(value);
      if (!m) bad_value(opt, "auto, foot or shank");
      a.mount = *m;
    } else if (opt.name == "--columns") {
      std::stringstream s(value);
      std::string name;
      while (std::getline(s, name, ',')) a.columns.push_back(name);
      if (a.columns.size() != kRequired.size() ||
          std::any_of(a.columns.begin(), a.columns.end(), [](const std::string& n) { return n.empty(); }))
        bad_value(opt, "7 names: T,AX,AY,AZ,GX,GY,GZ");
    }
  }
  if (a.csv.empty()) throw UsageError{"--csv FILE is required"};
  return a;
}

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r"), e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// Unit factors of a column after renaming: x-io names carry theirs.
struct Renamed {
  std::string text;           // the CSV with its header renamed and repeated rows dropped
  bool xio_units = false;     // x-io names: g and deg/s whatever --units says
  long repeated_rows = 0;
};

Renamed rename_and_dedup(const std::string& text, const PhaseArgs& a) {
  static const std::array<std::pair<std::string_view, std::string_view>, 10> kXio = {{
      {"Time (s)", "t"},
      {"Gyroscope X (deg/s)", "gx"}, {"Gyroscope Y (deg/s)", "gy"}, {"Gyroscope Z (deg/s)", "gz"},
      {"Accelerometer X (g)", "ax"}, {"Accelerometer Y (g)", "ay"}, {"Accelerometer Z (g)", "az"},
      {"Magnetometer X (uT)", "mx"}, {"Magnetometer Y (uT)", "my"}, {"Magnetometer Z (uT)", "mz"},
  }};
  Renamed r;
  std::size_t pos = 0;
  // Skip a byte-order mark and blank lines before the header.
  std::string_view view(text);
  if (view.starts_with("\xEF\xBB\xBF")) pos = 3;
  while (pos < text.size() && (text[pos] == '\n' || text[pos] == '\r')) ++pos;
  const std::size_t header_end = std::min(text.find('\n', pos), text.size());
  std::string header = text.substr(pos, header_end - pos);
  if (header.find('"') == std::string::npos) {
    std::stringstream s(header);
    std::string cell, out;
    bool first = true;
    while (std::getline(s, cell, ',')) {
      std::string name = trim(cell);
      if (!a.columns.empty()) {
        for (std::size_t k = 0; k < a.columns.size(); ++k)
          if (name == a.columns[k]) name = kRequired[k];
      } else {
        for (const auto& [from, to] : kXio)
          if (name == from) name = std::string(to), r.xio_units = true;
      }
      out += (first ? "" : ",") + name;
      first = false;
    }
    header = out;
  }
  r.text.reserve(text.size());
  r.text += header;
  r.text += '\n';
  // Data lines: an exact repeat of the previous line is dropped.
  std::string_view previous;
  std::size_t at = header_end < text.size() ? header_end + 1 : text.size();
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + at, end - at);
    if (line.ends_with('\r')) line.remove_suffix(1);
    if (!line.empty() && line == previous) {
      ++r.repeated_rows;
    } else {
      r.text.append(line);
      r.text += '\n';
      if (!line.empty()) previous = line;
    }
    at = end + 1;
  }
  return r;
}

int data_error(Io& io, const std::string& message) { return report_failure(io, kName, message); }

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

int run(const Args& args, Io& io) {
  PhaseArgs a;
  try {
    a = parse_args(args);
  } catch (const UsageError& e) {
    return usage_failure(io, "phase", e.message);
  }

  std::string error;
  const auto text = read_input_file(a.csv, io.in, error);
  if (!text) return data_error(io, error);
  const Renamed renamed = rename_and_dedup(*text, a);
  const signal::SessionCsv csv = signal::parse_session_csv(renamed.text);
  if (csv.status != signal::CsvStatus::ok) return data_error(io, a.csv + ": " + csv.message);

  // Required channels, full (no empty cell), and the optional magnetometer.
  std::array<const signal::Channel*, 6> imu{};
  for (std::size_t k = 1; k < kRequired.size(); ++k) {
    const std::string& name = !a.columns.empty() ? a.columns[k] : kRequired[k];
    imu[k - 1] = csv.find(kRequired[k]);
    if (!imu[k - 1]) {
      return data_error(io, a.csv + ": no column '" + name + "' (columns: t, " + csv.column_list() +
                                "; want t,ax,ay,az,gx,gy,gz or the x-io names)");
    }
    if (imu[k - 1]->series.t_s.size() != csv.rows)
      return data_error(io, a.csv + ": column '" + name + "' has " +
                                std::to_string(csv.rows - imu[k - 1]->series.t_s.size()) +
                                " empty cells: every row must hold a whole sample");
  }
  std::array<const signal::Channel*, 3> mag{csv.find("mx"), csv.find("my"), csv.find("mz")};
  const bool have_mag = mag[0] && mag[1] && mag[2] && mag[0]->series.t_s.size() == csv.rows &&
                        mag[1]->series.t_s.size() == csv.rows && mag[2]->series.t_s.size() == csv.rows;

  const std::size_t n = csv.rows;
  const double duration_s = csv.t_last_s - csv.t_first_s;
  if (n < kMinSamples || !(duration_s >= kMinDurationS))
    return data_error(io, a.csv + ": too few samples (" + std::to_string(n) + " over " + fixed(duration_s, 3) +
                              " s; need at least " + std::to_string(kMinSamples) + " over " +
                              fixed(kMinDurationS, 0) + " s)");

  const bool g_dps = renamed.xio_units || a.g_dps;
  const double accel_scale = g_dps ? kG : 1.0, gyro_scale = g_dps ? std::numbers::pi / 180.0 : 1.0;
  std::vector<ph::ImuSample> samples(n);
  std::vector<double> steps_s;
  steps_s.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    ph::ImuSample& s = samples[i];
    s.t_s = imu[0]->series.t_s[i];
    for (int k = 0; k < 3; ++k) {
      s.accel_mps2(k) = accel_scale * imu[static_cast<std::size_t>(k)]->series.value[i];
      s.gyro_rads(k) = gyro_scale * imu[static_cast<std::size_t>(k + 3)]->series.value[i];
      if (have_mag) s.field_uT(k) = mag[static_cast<std::size_t>(k)]->series.value[i];
    }
    if (i > 0) steps_s.push_back(s.t_s - samples[i - 1].t_s);
  }
  std::nth_element(steps_s.begin(), steps_s.begin() + static_cast<std::ptrdiff_t>(steps_s.size() / 2), steps_s.end());
  const double median_step_s = steps_s[steps_s.size() / 2];
  const double rate_hz = a.rate_hz.value_or(1.0 / median_step_s);

  ph::PhaseDetectorOptions o;
  o.rate_hz = rate_hz;
  o.mount = a.mount;
  const ph::PhaseTrack track = ph::detect_phases(samples, o);
  if (!track.ok) return data_error(io, a.csv + ": " + track.message);
  // The mount found, for a mount given: by an automatic run beside it (a given mount
  // segments the strides its own way, so its track cannot check it).
  ph::PhaseDetectorOptions automatic = o;
  automatic.mount = ph::Mount::automatic;
  const ph::Mount found = a.mount == ph::Mount::automatic ? track.mount : ph::detect_phases(samples, automatic).mount;

  nlohmann::json j;
  j["strides"] = nlohmann::json::array();
  for (const ph::StrideEvent& e : track.strides)
    j["strides"].push_back({{"start", e.t_start_s}, {"end", e.t_end_s}, {"dz_m", e.dz_m}, {"length_m", e.length_m},
                            {"class", std::string(ph::to_string(e.stride_class))},
                            {"stance_rate_rads", e.stance_rate_rads}});
  j["phases"] = nlohmann::json::array();
  for (const ph::PhaseSegment& s : track.segments)
    j["phases"].push_back({{"start", s.t_start_s}, {"end", s.t_end_s}, {"phase", std::string(physiod::to_string(s.phase))}});
  const ph::LegAxis& leg = track.leg;
  const auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  j["mount"] = {{"given", std::string(ph::to_string(a.mount))}, {"found", std::string(ph::to_string(found))}};
  j["axis"] = {{"sensor", vec(leg.axis)}, {"share", leg.axis_share}, {"up", vec(leg.up)}, {"axis_up_deg", leg.axis_up_deg},
               {"found", leg.found}};
  if (!write_file_atomically(a.json_out, api::json_text(j, 2) + "\n", io.out, error)) return data_error(io, error);

  int counts[3] = {0, 0, 0};
  double dz_min = 0.0, dz_max = 0.0;
  for (std::size_t i = 0; i < track.strides.size(); ++i) {
    const ph::StrideEvent& e = track.strides[i];
    ++counts[static_cast<int>(e.stride_class)];
    dz_min = i == 0 ? e.dz_m : std::min(dz_min, e.dz_m);
    dz_max = i == 0 ? e.dz_m : std::max(dz_max, e.dz_m);
  }
  std::ostringstream s;
  s << kName << ": " << a.csv << ": " << n << " samples over " << fixed(duration_s, 1) << " s at "
    << fixed(rate_hz, 1) << " Hz" << (a.rate_hz ? "" : " (median step)") << ", " << (g_dps ? "g, deg/s" : "m/s^2, rad/s");
  if (renamed.repeated_rows > 0) s << ", " << renamed.repeated_rows << " repeated rows dropped";
  s << "; " << track.strides.size() << " strides (" << counts[1] << " ascent, " << counts[2] << " descent, "
    << counts[0] << " level)";
  if (!track.strides.empty()) s << ", dz " << fixed(dz_min, 3) << " to " << fixed(dz_max, 3) << " m";
  s << "; " << track.segments.size() << " phase segments, " << track.counters.strides_discarded << " swings discarded";
  // The mount: the one given, checked against the one found, or the one found.
  const ph::Mount shown = a.mount == ph::Mount::automatic ? found : a.mount;
  s << "; mount " << ph::to_string(shown);
  if (a.mount == ph::Mount::automatic) {
    s << " (found)";
  } else if (found != ph::Mount::automatic && found != a.mount) {
    s << " (given; the data look like a " << ph::to_string(found) << ")";
  } else {
    s << " (given)";
  }
  if (leg.found) {
    s << ", main rotation axis (" << fixed(leg.axis.x(), 2) << ", " << fixed(leg.axis.y(), 2) << ", "
      << fixed(leg.axis.z(), 2) << ") in the sensor frame, share " << fixed(leg.axis_share, 2) << ", "
      << fixed(leg.axis_up_deg, 0) << " deg from up";
  } else {
    s << ", no rotation axis (no walking seen, or no rest to find up)";
  }
  io.err << s.str() << '\n';
  return kExitOk;
}

const Registration kReg{{"phase", "stair phase (ascending, descending, level, rest) from an ankle IMU CSV", kUsage,
                         run}};

}  // namespace
}  // namespace physiod::cli
