#pragma once
// Tracker calibration grids for tests.

#include <Eigen/Core>

#include "omniloc/sensors/tracker_calibration.hpp"

namespace omniloc::testing {

/// The thesis's 7 x 7 grid surveyed without distortion: each mean reading lies on its survey
/// point, with covariance variance_m2 * I.
inline TrackerGrid undistortedThesisGrid(double variance_m2) {
  TrackerGrid grid;
  grid.xs = thesisGridAxis();
  grid.ys = thesisGridAxis();
  for (double y : grid.ys) {
    for (double x : grid.xs) {
      grid.measured.emplace_back(x, y);
      grid.covariance.push_back(Eigen::Matrix2d::Identity() * variance_m2);
    }
  }
  return grid;
}

}  // namespace omniloc::testing
