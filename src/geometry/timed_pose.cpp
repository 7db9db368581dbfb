#include "omniloc/geometry/timed_pose.hpp"

#include <algorithm>
#include <cmath>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

bool interpolatePose(const std::vector<TimedPose>& trajectory, double t_s, Pose2& out,
                     double max_gap_s) {
  if (trajectory.empty() || t_s < trajectory.front().t_s - 1e-9 ||
      t_s > trajectory.back().t_s + 1e-9) {
    return false;
  }
  const auto it = std::lower_bound(trajectory.begin(), trajectory.end(), t_s,
                                   [](const TimedPose& p, double t) { return p.t_s < t; });
  if (it == trajectory.end()) {
    out = trajectory.back().T_world_platform;
    return true;
  }
  if (it == trajectory.begin() || std::abs(it->t_s - t_s) < 1e-12) {
    out = it->T_world_platform;
    return true;
  }
  const TimedPose& a = *(it - 1);
  const TimedPose& b = *it;
  if (b.t_s - a.t_s > max_gap_s) {
    return false;  // across a gap: nothing known in between
  }
  const double f = (t_s - a.t_s) / (b.t_s - a.t_s);
  const Pose2& pa = a.T_world_platform;
  const Pose2& pb = b.T_world_platform;
  out = Pose2(pa.translation() + f * (pb.translation() - pa.translation()),
              Rotation2(pa.heading() + f * angleDifference(pb.heading(), pa.heading())));
  return true;
}

}  // namespace omniloc
