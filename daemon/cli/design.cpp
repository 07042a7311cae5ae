// physio design: how much a set of calibration poses tells a calibration model
// (model/calibration/design.h, METHOD.md section 1 "Experimental design"): D- and
// G-efficiency against the D-optimal design over all poses, and the largest standardised
// variance at the poses. Prints one JSON object on stdout:
//   {"model":..,"poses":..,"n":..,"p":..,"d_efficiency":..,"g_efficiency":..,
//    "max_leverage":..,"det_information":..[,"inclination_deg":..]}
//
// --poses icosahedron | octahedron | FILE. FILE ('-': stdin) holds one pose a line: the up
// direction in the sensor frame (the accelerometer's reading at rest, any length) and,
// optionally, the heading of the pose in degrees (pose_set.h: of the +x axis, or +y when +x
// is near vertical, clockwise from magnetic north), "ux,uy,uz[,heading_deg]"; every line has
// a heading or none does. A first line with no number in it is a header; blank lines and
// lines starting with '#' are skipped. The I-Calibration models need the headings.
// Exit codes: 0 done (a not-fully-converged optimum is a warning line on stderr), 1 an
// unreadable or malformed FILE, a singular design or a failed optimum, 2 bad usage; every
// failure is one line on stderr.
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "api/json_text.h"
#include "daemon/cli/command.h"
#include "daemon/cli/options.h"
#include "daemon/cli/numbers.h"
#include "daemon/cli/text_file.h"
#include "model/calibration/design.h"
#include "model/calibration/pose_set.h"

namespace physiod::cli {
namespace {

namespace cal = calibration;

constexpr std::string_view kName = "physio design";
constexpr std::string_view kUsage =
    "--model accel6|accel9|mcal6|ellipsoid9|ical6|ical9 --poses icosahedron|octahedron|FILE\n"
    "       [--inclination-deg I]\n"
    "  FILE ('-': stdin): one pose a line, ux,uy,uz[,heading_deg]: the up direction in the sensor\n"
    "  frame and the heading of +x (+y when +x is within 20 deg of vertical), degrees clockwise\n"
    "  from magnetic north; a header line, blank lines and '#' lines are skipped. ical6/ical9\n"
    "  need headings and an inclination (default 60 deg). Prints {model, poses, n, p,\n"
    "  d_efficiency, g_efficiency, max_leverage, det_information} as JSON.";

struct DesignArgs {
  cal::DesignModel model = cal::DesignModel::accel9;
  std::string poses;
  double inclination_deg = 60.0;
};

constexpr OptionSpec kOptions[] = {{"--model"}, {"--poses"}, {"--inclination-deg"}};

DesignArgs parse_args(const Args& args) {
  DesignArgs a;
  bool have_model = false;
  for (const ParsedOption& opt : parse_options(args, kOptions).options) {
    const std::string& value = opt.value;
    if (opt.name == "--model") {
      const auto m = cal::parse_design_model(value);
      if (!m) bad_value(opt, "accel6, accel9, mcal6, ellipsoid9, ical6 or ical9");
      a.model = *m;
      have_model = true;
    } else if (opt.name == "--poses") {
      if (value.empty()) throw UsageError{"--poses needs icosahedron, octahedron or a file"};
      a.poses = value;
    } else if (opt.name == "--inclination-deg") {
      const auto v = to_double(value);
      if (!v || *v < -90.0 || *v > 90.0)
        bad_value(opt, "degrees in [-90, 90]");
      a.inclination_deg = *v;
    }
  }
  if (!have_model) throw UsageError{"--model is required"};
  if (a.poses.empty()) throw UsageError{"--poses is required"};
  return a;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r"), e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// The cells of a line as numbers, or nullopt when one is not a number.
std::optional<std::vector<double>> numbers_of(const std::string& line) {
  std::vector<double> v;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) {
    const auto x = to_double(trim(cell));
    if (!x) return std::nullopt;
    v.push_back(*x);
  }
  if (!line.empty() && line.back() == ',') return std::nullopt;
  return v;
}

// A header names columns: none of its cells is a number.
bool is_header(const std::string& line) {
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ','))
    if (to_double(trim(cell))) return false;
  return true;
}

// The pose file's rows as a pose set; false with the reason ("FILE:3: ...") on error.
bool parse_pose_file(const std::string& path, const std::string& text, cal::PoseSet& set, std::string& error) {
  std::vector<Eigen::Vector3d> ups;
  std::vector<double> headings;
  std::stringstream s(text);
  std::string raw;
  int line_no = 0, columns = 0;
  bool first_content = true;
  while (std::getline(s, raw)) {
    ++line_no;
    const std::string line = trim(raw);
    if (line.empty() || line.starts_with('#')) continue;
    const auto v = numbers_of(line);
    if (!v) {
      if (first_content && is_header(line)) {
        first_content = false;
        continue;
      }
      error = path + ":" + std::to_string(line_no) + ": not a row of numbers: '" + line + "'";
      return false;
    }
    first_content = false;
    if (v->size() != 3 && v->size() != 4) {
      error = path + ":" + std::to_string(line_no) + ": " + std::to_string(v->size()) +
              " values (want ux,uy,uz or ux,uy,uz,heading_deg)";
      return false;
    }
    if (columns == 0) columns = static_cast<int>(v->size());
    if (static_cast<int>(v->size()) != columns) {
      error = path + ":" + std::to_string(line_no) + ": " + std::to_string(v->size()) + " values where the first pose had " +
              std::to_string(columns) + " (give a heading on every line or on none)";
      return false;
    }
    ups.emplace_back((*v)[0], (*v)[1], (*v)[2]);
    if (columns == 4) headings.push_back((*v)[3]);
  }
  if (ups.empty()) {
    error = path + ": no poses";
    return false;
  }
  const cal::PoseSetBuild b = cal::make_pose_set(path, ups, headings);
  if (b.status != cal::Status::ok) {
    error = path + ": " + b.message;
    return false;
  }
  set = b.set;
  return true;
}

int failure(Io& io, const std::string& message) { return report_failure(io, kName, message); }

int run(const Args& args, Io& io) {
  DesignArgs a;
  try {
    a = parse_args(args);
  } catch (const UsageError& e) {
    return usage_failure(io, "design", e.message);
  }
  cal::PoseSet set;
  if (a.poses == "icosahedron") {
    set = cal::icosahedron_pose_set();
  } else if (a.poses == "octahedron") {
    set = cal::octahedron_pose_set();
  } else {
    std::string error;
    const auto text = read_input_file(a.poses, io.in, error);
    if (!text) return failure(io, error);
    if (!parse_pose_file(a.poses, *text, set, error)) return failure(io, error);
  }
  const cal::DesignOptions options{a.inclination_deg};
  const cal::DesignEvaluation e = cal::evaluate_design(a.model, set.poses, options);
  if (e.status != cal::DesignStatus::ok && e.status != cal::DesignStatus::not_converged)
    return failure(io, a.poses + ": " + e.message);

  nlohmann::json j;
  j["model"] = std::string(cal::to_string(a.model));
  j["poses"] = a.poses;
  j["n"] = e.n;
  j["p"] = e.p;
  j["d_efficiency"] = e.d_efficiency;
  j["g_efficiency"] = e.g_efficiency;
  j["max_leverage"] = e.max_leverage;
  j["det_information"] = e.det_information;
  if (cal::needs_heading(a.model)) j["inclination_deg"] = a.inclination_deg;
  io.out << api::json_text(j, 2) << '\n';
  if (e.status == cal::DesignStatus::not_converged) io.err << kName << ": warning: " << e.message << '\n';
  return kExitOk;
}

const Registration kReg{{"design", "D- and G-efficiency of a set of calibration poses for a calibration model", kUsage,
                         run}};

}  // namespace
}  // namespace physiod::cli
