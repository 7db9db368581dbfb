#include "omniloc/geometry/increment2.hpp"

#include "omniloc/geometry/small_angle.hpp"

namespace omniloc {

Pose2 exp(const Increment2& increment) {
  // Chord of the arc: length sinc(dpsi/2) * |d|, direction rotated by dpsi/2 (eq. 2.8).
  const double half = 0.5 * increment.dpsi_rad;
  const double scale = sinc(half);
  const Rotation2 R_half(half);
  const Eigen::Vector2d chord = R_half * Eigen::Vector2d(increment.dx_m, increment.dy_m) * scale;
  return {chord, Rotation2(increment.dpsi_rad)};
}

Increment2 log(const Pose2& T_start_end) {
  const double dpsi = T_start_end.heading();
  const double half = 0.5 * dpsi;
  const double scale = sinc(half);
  const Eigen::Vector2d d = Rotation2(-half) * T_start_end.translation() / scale;
  return {d.x(), d.y(), dpsi};
}

}  // namespace omniloc
