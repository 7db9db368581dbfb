#include "omniloc/odometry/pose_propagation.hpp"

#include <cmath>

#include "omniloc/geometry/small_angle.hpp"

namespace omniloc {

Pose2 propagatePose(const Pose2& T_world_platform, const Increment2& inc,
                    Eigen::Matrix3d* J_pose_pose, Eigen::Matrix3d* J_pose_increment) {
  // Mean heading over the sample, psi + dpsi/2: the pose's own (cos, sin) rotated by the
  // half-angle (a series for small angles), so no library trigonometry is needed here.
  const ArcTerms half = arcTerms(0.5 * inc.dpsi_rad);
  const Rotation2& R = T_world_platform.rotation();
  const double ca = half.cos * R.cos() - half.sin * R.sin();
  const double sa = half.sin * R.cos() + half.cos * R.sin();
  const double s = half.sinc;
  // World-frame displacement before the arc factor, and with it (eq. 2.8).
  const double c_x = inc.dx_m * ca - inc.dy_m * sa;
  const double c_y = inc.dx_m * sa + inc.dy_m * ca;
  const double dx = c_x * s;
  const double dy = c_y * s;

  if (J_pose_pose != nullptr) {
    *J_pose_pose << 1.0, 0.0, -dy, 0.0, 1.0, dx, 0.0, 0.0, 1.0;
  }
  if (J_pose_increment != nullptr) {
    const double ds = sincDerivative(0.5 * inc.dpsi_rad);
    *J_pose_increment << ca * s, -sa * s, 0.5 * (-c_y * s + c_x * ds),  //
        sa * s, ca * s, 0.5 * (c_x * s + c_y * ds),                     //
        0.0, 0.0, 1.0;
  }
  // The new heading's cos/sin: the mean heading's rotated by the half-angle once more.
  const double c_new = half.cos * ca - half.sin * sa;
  const double s_new = half.sin * ca + half.cos * sa;
  return {Eigen::Vector2d(T_world_platform.x() + dx, T_world_platform.y() + dy),
          Rotation2::fromAngleAndUnit(T_world_platform.heading() + inc.dpsi_rad, c_new, s_new)};
}

Eigen::Matrix3d propagateCovariance(const Eigen::Matrix3d& P, const Eigen::Matrix3d& J_pose_pose,
                                    const Eigen::Matrix3d& J_pose_increment,
                                    const Eigen::Matrix3d& C_increment) {
  // J_pose_pose = I + u e3^T with u = (-dy, dx, 0) (eq. 3.10), so
  // J P J^T = P + u p^T + p u^T + p33 u u^T with p = P e3: a rank-two update, no 3x3 products.
  const Eigen::Vector3d u(J_pose_pose(0, 2), J_pose_pose(1, 2), 0.0);
  const Eigen::Vector3d p = P.col(2);
  const Eigen::Vector3d w = p + 0.5 * P(2, 2) * u;
  Eigen::Matrix3d next = P + u * w.transpose() + w * u.transpose();
  // J_pose_increment = [B j; 0 1] (eq. 3.11: the increment's heading passes straight through),
  // so with C = [C11 c; c^T c22], J C J^T = [E B^T + t j^T, t; t^T, c22], E = B C11 + j c^T,
  // t = B c + c22 j: 2 x 2 products only.
  const Eigen::Matrix2d B = J_pose_increment.topLeftCorner<2, 2>();
  const Eigen::Vector2d j = J_pose_increment.topRightCorner<2, 1>();
  const Eigen::Vector2d c = C_increment.topRightCorner<2, 1>();
  const double c22 = C_increment(2, 2);
  const Eigen::Matrix2d E = B * C_increment.topLeftCorner<2, 2>() + j * c.transpose();
  const Eigen::Vector2d t = B * c + c22 * j;
  next.topLeftCorner<2, 2>().noalias() += E * B.transpose() + t * j.transpose();
  next.topRightCorner<2, 1>() += t;
  next.bottomLeftCorner<1, 2>() += t.transpose();
  next(2, 2) += c22;
  return 0.5 * (next + next.transpose());
}

}  // namespace omniloc
