// Where the sensor sits and how it is turned, from the data (issue 16): the leg's main
// rotation axis in the sensor frame, the up direction at rest, and whether the sensor is
// on a foot or on the shank. Streaming: fed one sample at a time, read at any time.
//
// Method.
//  - Main rotation axis: walking and stair gait rotate the foot and the shank mostly in
//    the sagittal plane, about the mediolateral axis (sagittal shank rate 3-6 rad/s at
//    mid-swing against 1-2 rad/s about the other axes: Aminian et al. 2002, "Spatio-
//    temporal parameters of gait measured by an ambulatory system using miniature
//    gyroscopes", J Biomech 35(5); Salarian et al. 2004, IEEE TBME 51(8), who put one
//    gyroscope on that axis). The axis is the principal eigenvector of the second moment
//    sum(omega omega^T) of the samples with |omega| > active_rate_rads (the swings: at
//    rest the gyroscope is noise), exponentially forgotten with memory_s (a few strides),
//    so a strap that slips is followed. Its sign: positive when the swings turn positively
//    about it, i.e. when the third moment sum((omega . axis)^3) is positive (the mid-swing
//    peak is the largest rate of the stride and has one sign, the stance rates are small).
//    With up known (below) the axis is sought perpendicular to it. axis_share = the second
//    moment about the axis / the trace: near 1 when the motion is planar. The sign is
//    the leg's on a shank (the mid-swing peak dominates); on a foot the push-off and the
//    swing are of a size, and on the gaitmap feet it flips between stairs up and down.
//  - Up at rest: the mean specific force direction over the samples with |omega| below
//    rest_rate_rads and | |a| - g | below rest_accel_mps2 (standing: the accelerometer
//    is gravity alone), in the sensor frame. Upside down or turned about the leg is no
//    error: the axis and up come out in whatever frame the sensor has.
//  - Mount: a foot is flat and still in mid-stance, a shank is not (it turns over the
//    planted foot; issue 16: 0.2-1.2 rad/s at the stillest sample of each stride on real
//    shank recordings). classify_mount() looks at the median of the strides' least stance
//    rates (StrideEvent::stance_rate_rads).
//
// Units: rad/s, m/s^2, s. Pure: Eigen and the standard library only.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/phase/phase_types.h"

namespace physiod::phase {

enum class Mount { automatic, foot, shank };
std::string_view to_string(Mount m);  // "auto", "foot", "shank"
std::optional<Mount> parse_mount(std::string_view name);

struct LegAxisOptions {
  double gravity_mps2 = 9.80665;
  // A swing sample: above the shank's and foot's stance rates (<= 1.2 rad/s, issue 16)
  // and well below the mid-swing peak (3-6 rad/s, Aminian et al. 2002).
  double active_rate_rads = 1.5;
  double memory_s = 10.0;          // time constant of the forgetting: 5-10 strides
  // Rest: a standing person sways at a few 0.01 rad/s; the ICM-20948's noise is ~0.002
  // rad/s over its 50 Hz band (datasheet: 0.015 dps/sqrt(Hz)).
  double rest_rate_rads = 0.1;
  double rest_accel_mps2 = 0.3;
};

std::string validate(const LegAxisOptions& o);

struct LegAxis {
  bool found = false;              // an axis (swings seen) and up (rest seen)
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // unit, sensor frame
  double axis_share = 0.0;         // 0..1
  Eigen::Vector3d up = Eigen::Vector3d::Zero();    // unit, sensor frame
  double axis_up_deg = 0.0;        // angle between them (a leg: near 90)
  long active_samples = 0, rest_samples = 0;
};

class LegAxisSearch {
 public:
  explicit LegAxisSearch(const LegAxisOptions& options) : options_(options) {}
  void feed(const ImuSample& s);
  LegAxis result() const;

 private:
  LegAxisOptions options_;
  bool have_previous_ = false;
  double previous_t_s_ = 0.0;
  Eigen::Matrix3d second_ = Eigen::Matrix3d::Zero();  // forgotten sum of omega omega^T
  std::array<double, 27> third_{};  // forgotten sum of omega_i omega_j omega_k, index 9i + 3j + k
  Eigen::Vector3d rest_sum_ = Eigen::Vector3d::Zero();
  long active_ = 0, rest_ = 0;
};

// The mount from the strides' least stance rates: foot when their median is below
// foot_rate_rads, shank otherwise; automatic (undecided) with fewer than min_strides.
// foot_rate_rads = 0.35: between the real feet (medians 0.06-0.22 rad/s on the gaitmap
// stairs and the x-io walks at 40-400 Hz, the real data's figure) and the shank, which
// turns over the planted foot at 0.2-1.2 rad/s at its stillest (issue 16's real shank
// recordings; tibial progression of ~10-15 degrees over the ~0.3 s of mid-stance,
// Perry and Burnfield 2010, ch. 4, is 0.6-0.9 rad/s; the simulated ankle: ~0.7).
struct MountOptions {
  double foot_rate_rads = 0.35;
  int min_strides = 3;
};
Mount classify_mount(const std::vector<double>& stance_rates_rads, const MountOptions& options = {});

}  // namespace physiod::phase
