#include "omniloc/odometry/pose_propagation.hpp"

#include <cmath>

#include "omniloc/geometry/small_angle.hpp"

namespace omniloc {

Pose2 propagatePose(const Pose2& T_world_platform, const Increment2& inc,
                    Eigen::Matrix3d* J_pose_pose, Eigen::Matrix3d* J_pose_increment) {
  const double half = 0.5 * inc.dpsi_rad;
  const double a = T_world_platform.heading() + half;  // mean heading over the sample
  const double ca = std::cos(a);
  const double sa = std::sin(a);
  const double s = sinc(half);
  // World-frame displacement before the arc factor, and with it (eq. 2.8).
  const double c_x = inc.dx_m * ca - inc.dy_m * sa;
  const double c_y = inc.dx_m * sa + inc.dy_m * ca;
  const double dx = c_x * s;
  const double dy = c_y * s;

  if (J_pose_pose != nullptr) {
    *J_pose_pose << 1.0, 0.0, -dy, 0.0, 1.0, dx, 0.0, 0.0, 1.0;
  }
  if (J_pose_increment != nullptr) {
    const double ds = sincDerivative(half);
    *J_pose_increment << ca * s, -sa * s, 0.5 * (-c_y * s + c_x * ds),  //
        sa * s, ca * s, 0.5 * (c_x * s + c_y * ds),                     //
        0.0, 0.0, 1.0;
  }
  return {T_world_platform.x() + dx, T_world_platform.y() + dy,
          T_world_platform.heading() + inc.dpsi_rad};
}

Eigen::Matrix3d propagateCovariance(const Eigen::Matrix3d& P, const Eigen::Matrix3d& J_pose_pose,
                                    const Eigen::Matrix3d& J_pose_increment,
                                    const Eigen::Matrix3d& C_increment) {
  Eigen::Matrix3d next = J_pose_pose * P * J_pose_pose.transpose() +
                         J_pose_increment * C_increment * J_pose_increment.transpose();
  return 0.5 * (next + next.transpose());
}

}  // namespace omniloc
