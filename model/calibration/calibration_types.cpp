// Names and parameter counts of the calibration value types (calibration_types.h).
#include "model/calibration/calibration_types.h"

#include <array>
#include <utility>

namespace physiod::calibration {

std::string_view to_string(Sensor s) { return s == Sensor::accel ? "accel" : "mag"; }

std::string method_name(Method m, Sensor s) {
  const bool accel = s == Sensor::accel;
  switch (m) {
    case Method::magnitude6: return accel ? "accel6" : "mcal6";
    case Method::magnitude9: return accel ? "accel9" : "mcal9";
    case Method::ellipsoid9: return "ellipsoid9";
    case Method::ical6: return "ical6";
    case Method::ical9: return "ical9";
    case Method::ical12: return "ical12";
    case Method::combined: return "combined";
  }
  return "unknown";
}

std::optional<Method> method_from_name(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, Method>, 9> kNames = {{
      {"accel6", Method::magnitude6},
      {"mcal6", Method::magnitude6},
      {"accel9", Method::magnitude9},
      {"mcal9", Method::magnitude9},
      {"ellipsoid9", Method::ellipsoid9},
      {"ical6", Method::ical6},
      {"ical9", Method::ical9},
      {"ical12", Method::ical12},
      {"combined", Method::combined},
  }};
  for (const auto& [n, m] : kNames)
    if (n == name) return m;
  return std::nullopt;
}

int parameter_count(Method m) {
  switch (m) {
    case Method::magnitude6:
    case Method::ical6: return 6;
    case Method::magnitude9:
    case Method::ellipsoid9:
    case Method::ical9: return 9;
    case Method::ical12:
    case Method::combined: return 12;
  }
  return 0;
}

int minimum_observations(Method m) {
  switch (m) {
    case Method::ical6:
    case Method::ical9:
    case Method::ical12: return parameter_count(m);
    case Method::combined: return 10;
    default: return parameter_count(m) + 1;
  }
}

std::string_view to_string(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::fallback: return "fallback";
    case Status::ill_conditioned: return "ill_conditioned";
    case Status::too_few_observations: return "too_few_observations";
    case Status::invalid_input: return "invalid_input";
    case Status::not_converged: return "not_converged";
  }
  return "unknown";
}

}  // namespace physiod::calibration
