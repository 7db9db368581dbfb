#pragma once
// The range-bearing sensor's noise and delay from runs with ground truth.

#include <vector>

#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/sensors/landmark_observation.hpp"
#include "omniloc/sensors/range_bearing_model.hpp"

namespace omniloc {

struct LandmarkRun {
  std::vector<LandmarkObservation> sightings;
  std::vector<TimedPose> truth;
};

struct LandmarkSensorCalibrationOptions {
  double delay_max_s = 0.3;
  double delay_step_s = 0.005;
  double range_bin_m = 1.0;  ///< ranges are binned this wide to fit the range noise's growth
};

struct LandmarkSensorCalibration {
  RangeBearingSensor sensor;      ///< mount as given; delay, range and bearing noise fitted
  int sightings = 0;              ///< used (within the truth, on the map)
  double bearing_bias_rad = 0.0;  ///< median bearing residual (not corrected: reported)
  double range_bias_m = 0.0;      ///< median range residual (reported)
  /// The range std of each bin (RMS range in it [m], std [m], sightings), the fit's data.
  struct RangeBin {
    double range_m;
    double std_m;
    int count;
  };
  std::vector<RangeBin> range_bins;
};

/// Residuals of every sighting against the truth's pose at its time (the sensor at
/// T_platform_sensor, given):
/// - the delay: the shift of the truth's time in [0, delay_max_s] that minimises the bearings'
///   robust spread (1.4826 x the median absolute deviation), which motion at the wrong time
///   inflates while the platform turns;
/// - bearing_std: the std of the bearings at that delay within 5 robust spreads of their
///   median (the gate takes the gross outliers; the heavy tails inside stay, since the filter
///   sees them);
/// - the range noise: the same std of the ranges in bins of range_bin_m, fitted as
///   std^2 = range_std^2 + (range_std_per_m r)^2 by least squares over the bins (weighted by
///   their counts, non-negative).
/// Throws std::invalid_argument without usable sightings.
LandmarkSensorCalibration calibrateLandmarkSensor(const std::vector<LandmarkRun>& runs,
                                                  const LandmarkMap& map,
                                                  const Pose2& T_platform_sensor,
                                                  const LandmarkSensorCalibrationOptions& = {});

}  // namespace omniloc
