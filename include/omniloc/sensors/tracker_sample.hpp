#pragma once
// One raw reading of the absolute position sensor (the magnetic tracker).

#include <Eigen/Core>

namespace omniloc {

/// A raw tracker reading [m], world (tracker) frame, stamped with its arrival time [s].
struct TrackerSample {
  double t_s = 0.0;
  Eigen::Vector2d p_raw = Eigen::Vector2d::Zero();
};

}  // namespace omniloc
