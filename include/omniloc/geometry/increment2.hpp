#pragma once
// A motion of the platform over one sample, expressed in the platform frame at its start.
//
// The thesis (2.8) integrates a pose with constant curvature over the sample: the platform moves
// with a constant body-frame twist (vx, vy, omega) for dt, and the increment is (dPx, dPy, dpsi) =
// twist * dt. This is exactly the SE(2) exponential map, so Increment2 is kept distinct from Pose2:
// an increment is a motion (a tangent vector), a pose is a transform.

#include <Eigen/Core>

#include "omniloc/geometry/pose2.hpp"

namespace omniloc {

struct Increment2 {
  double dx_m = 0.0;     ///< forward (platform x) displacement, twist vx * dt
  double dy_m = 0.0;     ///< leftward (platform y) displacement, twist vy * dt
  double dpsi_rad = 0.0; ///< heading change, CCW, not wrapped (may exceed pi in principle)

  Eigen::Vector3d vector() const { return {dx_m, dy_m, dpsi_rad}; }
  static Increment2 fromVector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
};

/// T_start_end of a constant-twist motion (SE(2) exp; eqs. 2.8-2.9 of the thesis for one step).
Pose2 exp(const Increment2& increment);

/// Inverse of exp for |heading| < pi: the constant-twist increment that moves T_start to T_end,
/// given as T_start_end.
Increment2 log(const Pose2& T_start_end);

}  // namespace omniloc
