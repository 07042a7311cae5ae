// physio wmm: the local references of a calibration at a place and date: the World
// Magnetic Model 2025 field (model/geomag/wmm.h) and WGS-84 normal gravity
// (model/geomag/gravity.h), as one JSON object on stdout.
// Exit codes: 0 done, 1 the model refuses the place or date (outside WMM2025's validity),
// 2 bad usage; every failure is one line on stderr.
#include "api/json_text.h"
#include "model/geomag/wmm.h"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "daemon/cli/command.h"
#include "daemon/cli/options.h"
#include "model/geomag/gravity.h"
#include "model/geomag/wmm_coefficients.h"

namespace physiod::cli {
namespace {

constexpr std::string_view kName = "physio wmm";
constexpr std::string_view kUsage =
    "--lat DEG --lon DEG [--alt-m M] [--date YYYY-MM-DD | --year DECIMAL]\n"
    "  Geodetic latitude and longitude (east positive) in degrees, height in metres above the\n"
    "  WGS-84 ellipsoid (default 0). --date defaults to today (UTC); --year is a decimal year\n"
    "  (2027.5). WMM2025 is valid from 2025.0 to 2030.0, from -1 km to 850 km.\n"
    "  Prints {\"model\",\"date\",\"decimal_year\",\"lat_deg\",\"lon_deg\",\"alt_m\",\"x_nT\",\"y_nT\",\n"
    "  \"z_nT\",\"h_nT\",\"f_nT\",\"inclination_deg\",\"declination_deg\",\"g_mps2\"}: X north, Y east,\n"
    "  Z down, inclination positive downwards, declination east of true north, g the normal\n"
    "  gravity there.";

struct WmmArgs {
  std::optional<double> lat_deg, lon_deg;
  double alt_m = 0.0;
  std::optional<std::string> date;  // --date, as given
  std::optional<double> year;       // --year
};

constexpr OptionSpec kOptions[] = {{"--lat"}, {"--lon"}, {"--alt-m"}, {"--date"}, {"--year"}};

WmmArgs parse_args(const Args& args) {
  WmmArgs a;
  for (const ParsedOption& opt : parse_options(args, kOptions).options) {
    const std::string& value = opt.value;
    if (opt.name == "--lat") {
      a.lat_deg = number_value(opt, "degrees");
    } else if (opt.name == "--lon") {
      a.lon_deg = number_value(opt, "degrees");
    } else if (opt.name == "--alt-m") {
      a.alt_m = number_value(opt, "metres");
    } else if (opt.name == "--date") {
      if (!geomag::decimal_year_from_iso(value))
        bad_value(opt, "a calendar date YYYY-MM-DD");
      a.date = value;
    } else {
      a.year = number_value(opt, "a decimal year such as 2027.5");
    }
  }
  if (!a.lat_deg) throw UsageError{"--lat DEG is required"};
  if (!a.lon_deg) throw UsageError{"--lon DEG is required"};
  if (a.date && a.year) throw UsageError{"give --date or --year, not both"};
  return a;
}

// Today's UTC date as YYYY-MM-DD.
std::string today_utc() {
  const std::chrono::year_month_day d{std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now())};
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d-%02u-%02u", static_cast<int>(d.year()), static_cast<unsigned>(d.month()),
                static_cast<unsigned>(d.day()));
  return buf;
}

int run(const Args& args, Io& io) {
  WmmArgs a;
  try {
    a = parse_args(args);
  } catch (const UsageError& e) {
    return usage_failure(io, "wmm", e.message);
  }
  if (!a.year && !a.date) a.date = today_utc();
  const double year = a.year ? *a.year : *geomag::decimal_year_from_iso(*a.date);

  const geomag::WmmResult r = geomag::wmm_field({*a.lat_deg, *a.lon_deg, a.alt_m}, year);
  if (r.status != geomag::WmmStatus::ok) {
    io.err << kName << ": " << r.message << '\n';
    return kExitFailure;
  }
  const geomag::FieldElements& f = r.field;
  nlohmann::ordered_json j;
  j["model"] = geomag::wmm2025_coefficients().model_name;
  j["date"] = a.date ? nlohmann::ordered_json(*a.date) : nlohmann::ordered_json(nullptr);
  j["decimal_year"] = year;
  j["lat_deg"] = *a.lat_deg;
  j["lon_deg"] = *a.lon_deg;
  j["alt_m"] = a.alt_m;
  j["x_nT"] = f.x_nT;
  j["y_nT"] = f.y_nT;
  j["z_nT"] = f.z_nT;
  j["h_nT"] = f.h_nT;
  j["f_nT"] = f.f_nT;
  j["inclination_deg"] = f.inclination_deg;
  j["declination_deg"] = f.declination_deg;
  j["g_mps2"] = geomag::normal_gravity_mps2(*a.lat_deg, a.alt_m);
  io.out << api::json_text(j, 2) << '\n';
  return kExitOk;
}

const Registration kReg{
    {"wmm", "the WMM2025 geomagnetic field and WGS-84 normal gravity at a place and date", kUsage, run}};

}  // namespace
}  // namespace physiod::cli
