// One breath as a gas analyser reports it (breath-by-breath), with the host's receive
// time. The value type drivers/gas produces, the analyser-export reader
// (analyser_table.h) produces and the session pipeline consumes.
// Units are in the member names (DESIGN.md conventions); a channel the analyser does not
// send is absent (std::nullopt), never zero.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace physiod::signal {

struct BreathRecord {
  double t_s = 0.0;                     // analyser time, s from the analyser's test start
  std::int64_t received_ns = 0;         // host CLOCK_MONOTONIC when its last byte arrived
  std::optional<double> vo2_ml_min;     // O2 uptake, STPD
  std::optional<double> vco2_ml_min;    // CO2 output, STPD
  std::optional<double> hr_bpm;
  std::optional<double> rf_bpm;         // breathing frequency, breaths/min
  std::optional<double> vt_l;           // tidal volume, l BTPS
  std::optional<double> ve_l_min;       // minute ventilation, l/min BTPS
  std::optional<double> feo2_pct;       // end-tidal / expired O2 fraction, %
  std::optional<double> feco2_pct;
  std::optional<double> rer;            // VCO2 / VO2 as the analyser reports it
  // Values outside the physiological range of breath_ranges(): kept, but named here
  // ("hr_bpm 312 outside 25..250") so that the pipeline can down-weight or drop them.
  std::vector<std::string> flags;
};

// The quantities an analyser export holds and the session CSV carries (a subset of the
// record's channels). Units are those of the session CSV, in the names.
enum class BreathQuantity { vo2_ml_min, vco2_ml_min, hr_bpm, rf_bpm, vt_l, ve_l_min };
inline constexpr std::size_t kBreathQuantities = 6;
std::string_view quantity_name(BreathQuantity q);  // the session CSV column: "vo2_ml_min", ...
// The record's member that holds quantity q.
std::optional<double>& value(BreathRecord& b, BreathQuantity q);
const std::optional<double>& value(const BreathRecord& b, BreathQuantity q);

// The plausible range of one channel (inclusive), for flagging.
struct ChannelRange {
  const char* name;   // the member's name, e.g. "hr_bpm"
  double lo, hi;
};

// Ranges of an adult at rest to maximal exercise (generous: flags mean "look at this",
// not "impossible"). VO2 max of elite endurance athletes reaches ~6500 ml/min; HR 25 to
// 250 bpm covers bradycardic athletes at rest to maximal HR; RER 0.6 to 1.6 spans fat
// oxidation to hyperventilation past the respiratory compensation point.
inline constexpr ChannelRange kBreathRanges[] = {
    {"vo2_ml_min", 50.0, 8000.0}, {"vco2_ml_min", 40.0, 9000.0}, {"hr_bpm", 25.0, 250.0},
    {"rf_bpm", 3.0, 90.0},        {"vt_l", 0.1, 7.0},            {"ve_l_min", 1.0, 300.0},
    {"feo2_pct", 10.0, 21.0},     {"feco2_pct", 0.0, 10.0},      {"rer", 0.6, 1.6},
};

}  // namespace physiod::signal
