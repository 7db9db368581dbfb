#pragma once
// A pose at a time, and a trajectory of them looked up between samples.

#include <limits>
#include <vector>

#include "omniloc/geometry/pose2.hpp"

namespace omniloc {

struct TimedPose {
  double t_s = 0.0;
  Pose2 T_world_platform;
};

/// The trajectory's pose at t_s, interpolated linearly (heading along the shorter arc). The
/// poses must be sorted by time; t_s outside their span, or between two samples more than
/// max_gap_s apart (a gap in a motion capture), returns false.
bool interpolatePose(const std::vector<TimedPose>& trajectory, double t_s, Pose2& out,
                     double max_gap_s = std::numeric_limits<double>::infinity());

}  // namespace omniloc
