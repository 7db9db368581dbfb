#pragma once
// Tracker calibration grids for tests.

#include <Eigen/Core>

#include "omniloc/sensors/tracker_calibration.hpp"

namespace omniloc::testing {

/// The thesis's 7 x 7 grid surveyed through `reading` (true point -> mean reading), each mean
/// with covariance variance_m2 * I.
template <typename Reading>
TrackerGrid thesisGridThrough(Reading reading, double variance_m2) {
  TrackerGrid grid;
  grid.xs = thesisGridAxis();
  grid.ys = thesisGridAxis();
  for (double y : grid.ys) {
    for (double x : grid.xs) {
      grid.measured.push_back(reading(Eigen::Vector2d(x, y)));
      grid.covariance.push_back(Eigen::Matrix2d::Identity() * variance_m2);
    }
  }
  return grid;
}

/// The same without distortion: each mean reading lies on its survey point.
inline TrackerGrid undistortedThesisGrid(double variance_m2) {
  return thesisGridThrough([](const Eigen::Vector2d& p) { return p; }, variance_m2);
}

}  // namespace omniloc::testing
