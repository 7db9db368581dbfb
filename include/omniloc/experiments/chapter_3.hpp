#pragma once
// The thesis's Chapter 3 calibration experiments in simulation: Tables 3.1-3.4.

#include "omniloc/calibration/gyro_calibration.hpp"
#include "omniloc/calibration/odometry_calibration.hpp"
#include "omniloc/experiments/parallel.hpp"

namespace omniloc {

struct Chapter3Results {
  /// Tables 3.1 and 3.2: series of straights (4 m and 8 m at 0.2, 0.6, 1.0 m/s) and circles
  /// (R = 1 m, 0.3 m/s, ccw and cw), all calibrated together (so the correlated fit sees both).
  OdometryCalibration odometry;
  /// Tables 3.3 and 3.4: circles at 0.16 and 0.30 rad/s, both directions.
  GyroScaleCalibration gyro;
};

/// `runs` runs per series, AWC so the wheels do not fight, seeds from 1. Odometry series with
/// random errors (the systematic ones calibrated out, as (3.4) assumes); gyro series with the
/// default errors (the direction-dependent scale of Table 3.3). The runs on parallel.jobs
/// threads: the results are the same for any number.
Chapter3Results runChapter3(int runs, const ParallelOptions& parallel = {});

}  // namespace omniloc
