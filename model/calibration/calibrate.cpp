// The calibration entry points: validation, dispatch with auto and fallbacks, quality and
// acceptance (see the header).
#include "model/calibration/calibrate.h"

#include <cmath>
#include <numbers>

#include "model/calibration/quality.h"
#include "model/common/units.h"
#include "model/text/number_format.h"

namespace physiod::calibration {
namespace {

CalibrationResult refused(Status s, std::string message, Method requested, Sensor sensor) {
  CalibrationResult r;
  r.status = s;
  r.message = std::move(message);
  r.requested = requested;
  r.calibration.sensor = sensor;
  r.calibration.method = requested;
  return r;
}

// The first observation with a NaN or infinite value among the vectors a calibration uses.
std::optional<std::size_t> first_non_finite(std::span<const Observation> obs, bool with_mag) {
  for (std::size_t i = 0; i < obs.size(); ++i)
    if (!obs[i].accel.allFinite() || (with_mag && !obs[i].mag.allFinite())) return i;
  return std::nullopt;
}

// One method's outcome, whichever module ran it.
struct Run {
  Status status = Status::invalid_input;
  std::string message;
  Calibration calibration;
  double condition_number = 0.0;
  int iterations = 0;
};

Run run_magnitude_method(std::span<const Eigen::Vector3d> raw, double reference, Sensor sensor, Method m,
                         const CalibrateOptions& options) {
  if (m == Method::ellipsoid9) {
    const EllipsoidFit e = fit_ellipsoid(raw, reference, sensor, options.ellipsoid);
    return {e.status, e.message, e.calibration, e.condition_number, e.iterations};
  }
  const MagnitudeFit f = calibrate_magnitude(raw, reference, sensor, m, options.magnitude);
  return {f.status, f.message, f.calibration, f.condition_number, f.iterations};
}

Run run_inclination(std::span<const Eigen::Vector3d> up, std::span<const Eigen::Vector3d> mag, const Reference& ref,
                    Method m, const CalibrateOptions& options) {
  const InclinationFit f = calibrate_inclination(up, mag, ref, m, options.inclination);
  return {f.status, f.message, f.calibration, f.condition_number, f.iterations};
}

bool has_estimate(Status s) { return s == Status::ok || s == Status::fallback || s == Status::not_converged; }

CalibrationResult result_of(const Run& run, Method requested, Sensor sensor, const CalibrateOptions& options) {
  CalibrationResult r;
  r.status = run.status;
  r.message = run.message;
  r.requested = requested;
  r.calibration = run.calibration;
  r.calibration.sensor = sensor;
  if (!has_estimate(run.status)) r.calibration.method = requested;
  r.calibration.raw_units = options.raw_units;
  r.iterations = run.iterations;
  return r;
}

// Poses that differ are the first condition of every calibration: the up directions must
// span 3-D. A magnitude fit could otherwise map the noise of one repeated pose onto a
// sphere and look perfect (the I-Calibrations check this themselves, with their condition
// number). No accelerometer data (all zero): not checked.
std::optional<std::string> poses_alike(std::span<const Eigen::Vector3d> up, const CalibrateOptions& options) {
  bool any = false;
  for (const Eigen::Vector3d& v : up) any = any || v.norm() > 0.0;
  if (!any) return std::nullopt;
  const double spread = direction_spread(up);
  if (spread >= options.inclination.min_up_spread) return std::nullopt;
  return poses_too_alike_message(spread, options.inclination.min_up_spread, std::nullopt);
}

void accept(CalibrationResult& r, const Reference& ref, const CalibrateOptions& options) {
  r.quality.failures = check_acceptance(r, ref, options.acceptance);
  r.quality.accepted = r.quality.failures.empty();
}

}  // namespace

CalibrationResult calibrate_accelerometer(std::span<const Observation> obs, const Reference& ref, Method m,
                                          const CalibrateOptions& options) {
  const std::string name = method_name(m, Sensor::accel);
  if (m != Method::magnitude6 && m != Method::magnitude9 && m != Method::ellipsoid9)
    return refused(Status::invalid_input, name + " is a magnetometer method; the accelerometer takes accel6, accel9 or ellipsoid9",
                   m, Sensor::accel);
  if (!std::isfinite(ref.g_mps2) || !(ref.g_mps2 > 0.0))
    return refused(Status::invalid_input, "the reference gravity must be positive and finite (is " + text::significant(ref.g_mps2) +
                                              " m/s^2)", m, Sensor::accel);
  if (const auto bad = first_non_finite(obs, false))
    return refused(Status::invalid_input, "observation " + std::to_string(*bad) + " has a NaN or infinite acceleration", m,
                   Sensor::accel);
  const int needed = minimum_observations(m);
  if (static_cast<int>(obs.size()) < needed)
    return refused(Status::too_few_observations,
                   std::to_string(obs.size()) + " poses given, " + name + " needs at least " + std::to_string(needed), m,
                   Sensor::accel);

  std::vector<Eigen::Vector3d> raw(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) raw[i] = obs[i].accel;
  if (const auto alike = poses_alike(raw, options)) return refused(Status::ill_conditioned, *alike, m, Sensor::accel);
  const Run run = run_magnitude_method(raw, ref.g_mps2, Sensor::accel, m, options);
  CalibrationResult r = result_of(run, m, Sensor::accel, options);
  if (!has_estimate(run.status)) return r;
  r.quality = magnitude_quality(raw, r.calibration, ref.g_mps2);
  r.quality.condition_number = run.condition_number;
  accept(r, ref, options);
  return r;
}

CalibrationResult calibrate_accelerometer_auto(std::span<const Observation> obs, const Reference& ref,
                                               const CalibrateOptions& options) {
  CalibrationResult nine = calibrate_accelerometer(obs, ref, Method::magnitude9, options);
  if (nine.status == Status::ok) {
    nine.message = "auto: " + nine.message;
    return nine;
  }
  // Only what accel6 can do better falls back: too few poses for nine parameters, or
  // nine the poses do not determine. Bad input and alike poses defeat accel6 as well.
  if (nine.status == Status::invalid_input) return nine;
  std::vector<Eigen::Vector3d> raw(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) raw[i] = obs[i].accel;
  if (const auto alike = poses_alike(raw, options)) return refused(Status::ill_conditioned, *alike, Method::magnitude9, Sensor::accel);
  const std::string reason = "auto: accel9 cannot run (" + nine.message + ")";
  CalibrationResult six = calibrate_accelerometer(obs, ref, Method::magnitude6, options);
  six.requested = Method::magnitude9;
  if (six.status == Status::ok) {
    six.status = Status::fallback;
    six.message = reason + "; accel6 was used instead: " + six.message;
  } else {
    six.message = reason + "; the accel6 fallback failed too: " + six.message;
  }
  return six;
}

CalibrationResult calibrate_magnetometer(std::span<const Observation> obs, const Calibration& accel, const Reference& ref,
                                         std::optional<Method> m, const std::vector<Eigen::Vector3d>* true_mag_calibrated,
                                         const CalibrateOptions& options) {
  const Method requested = m.value_or(Method::combined);
  const std::string name = m ? method_name(*m, Sensor::mag) : std::string("auto");
  if (!std::isfinite(ref.field_uT) || !(ref.field_uT > 0.0))
    return refused(Status::invalid_input, "the reference field must be positive and finite (is " + text::significant(ref.field_uT) +
                                              " uT)", requested, Sensor::mag);
  if (!std::isfinite(ref.inclination_rad) || std::abs(ref.inclination_rad) > 0.5 * std::numbers::pi)
    return refused(Status::invalid_input, "the reference inclination must be within +-90 deg (is " +
                                              text::significant(ref.inclination_rad * kDegPerRad) + " deg)", requested, Sensor::mag);
  if (!accel.G.allFinite() || !accel.o.allFinite())
    return refused(Status::invalid_input, "the accelerometer calibration is not finite", requested, Sensor::mag);
  if (const auto bad = first_non_finite(obs, true))
    return refused(Status::invalid_input, "observation " + std::to_string(*bad) + " has a NaN or infinite value", requested,
                   Sensor::mag);
  if (true_mag_calibrated && true_mag_calibrated->size() != obs.size())
    return refused(Status::invalid_input, std::to_string(true_mag_calibrated->size()) + " true field vectors for " +
                                              std::to_string(obs.size()) + " observations", requested, Sensor::mag);
  const int needed = minimum_observations(requested);
  if (static_cast<int>(obs.size()) < needed)
    return refused(Status::too_few_observations,
                   std::to_string(obs.size()) + " poses given, " + (m ? name : "auto (combined)") + " needs at least " +
                       std::to_string(needed), requested, Sensor::mag);

  std::vector<Eigen::Vector3d> mag(obs.size()), up(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    mag[i] = obs[i].mag;
    up[i] = accel.apply(obs[i].accel);
  }

  Run run;
  const bool inclination_method = requested == Method::ical6 || requested == Method::ical9 ||
                                  requested == Method::ical12 || requested == Method::combined;
  const std::optional<std::string> alike = poses_alike(up, options);
  if (!inclination_method) {
    if (alike) return refused(Status::ill_conditioned, *alike, requested, Sensor::mag);
    run = run_magnitude_method(mag, ref.field_uT, Sensor::mag, requested, options);
  } else {
    // Why the inclination calibration cannot run, if it cannot: then ellipsoid9 runs instead.
    std::string fallback_reason;
    const double sin_i = std::sin(ref.inclination_rad);
    if (std::abs(sin_i) < options.inclination.min_abs_sin_inclination) {
      fallback_reason = name + " was asked for, but the location is near the magnetic equator (inclination " +
                        text::fixed(ref.inclination_rad * kDegPerRad, 1) + " deg, |sin I| = " +
                        text::fixed(std::abs(sin_i), 3) + " < " +
                        text::significant(options.inclination.min_abs_sin_inclination, 2) +
                        "), where the inclination equation carries almost no scale information";
    } else if (!m) {
      const Run probe = run_inclination(up, mag, ref, Method::ical9, options);
      // Poses too alike defeat the fallback as well: the probe's refusal says so.
      if (probe.status == Status::ill_conditioned && alike) return result_of(probe, requested, Sensor::mag, options);
      if (probe.status == Status::ill_conditioned)
        fallback_reason = "auto: the inclination calibration is ill-conditioned (" + probe.message + ")";
      else if (probe.status != Status::ok)
        return result_of(probe, requested, Sensor::mag, options);
    }
    if (fallback_reason.empty()) {
      run = run_inclination(up, mag, ref, requested, options);
      if (run.status == Status::ok && !m) run.message = "auto: " + run.message;
    } else {
      if (alike) return refused(Status::ill_conditioned, fallback_reason + "; " + *alike, requested, Sensor::mag);
      run = run_magnitude_method(mag, ref.field_uT, Sensor::mag, Method::ellipsoid9, options);
      if (run.status == Status::ok) {
        run.status = Status::fallback;
        run.message = fallback_reason + "; ellipsoid9 (magnitude calibration) was used instead: " + run.message;
      } else {
        run.message = fallback_reason + "; the ellipsoid9 fallback failed too: " + run.message;
      }
    }
  }

  CalibrationResult r = result_of(run, requested, Sensor::mag, options);
  if (!has_estimate(run.status)) return r;
  r.quality = magnitude_quality(mag, r.calibration, ref.field_uT);
  r.quality.condition_number = run.condition_number;
  std::vector<Eigen::Vector3d> mag_cal(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) mag_cal[i] = r.calibration.apply(mag[i]);
  const InclinationErrors inc = inclination_errors(up, mag_cal, ref.inclination_rad);
  r.quality.inclination_error_mean_deg = inc.mean_deg;
  r.quality.inclination_error_rms_deg = inc.rms_deg;
  if (true_mag_calibrated) r.quality.heading_rms_deg = heading_rms_deg(up, mag_cal, *true_mag_calibrated);
  accept(r, ref, options);
  return r;
}

}  // namespace physiod::calibration
