#pragma once
// The tracker's delay from one run (beyond the thesis, which judged ~180 ms by eye).

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace omniloc {

struct TimedPoint {
  double t_s = 0.0;
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
};

struct TrackerDelayEstimate {
  double delay_s = 0.0;
  double rms_residual_m = 0.0;  ///< of the aligned fixes at the estimate
  int fixes_used = 0;
  int windows_used = 0;
};

/// Aligns the tracker track with a dead-reckoning track (odometry + gyro, no tracker) around
/// the moments the platform starts and stops. In each window the fixes (arrival times t_j,
/// calibrated positions) are compared with the dead reckoning at t_j - tau under the best
/// similarity transform of that window (Umeyama: scale, rotation, translation), which absorbs
/// the dead reckoning's drift, its heading error and its odometry scale error. In steady motion
/// a time shift is such a transform too (a translation on a straight, a rotation on a circle),
/// so it is the speed changes at start and stop that fix tau. Returns the tau in [lo, hi]
/// minimising the summed squared residual (scan in `step`, golden section to 0.1 ms). Throws
/// std::invalid_argument when no window holds enough fixes.
TrackerDelayEstimate estimateTrackerDelay(const std::vector<TimedPoint>& dead_reckoning,
                                          const std::vector<TimedPoint>& fixes,
                                          const std::vector<std::pair<double, double>>& windows,
                                          double lo, double hi, double step = 0.005);

}  // namespace omniloc
