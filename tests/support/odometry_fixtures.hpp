#pragma once
// Encoder readings that realise a given platform increment exactly (constant steering).

#include <cmath>

#include "omniloc/geometry/increment2.hpp"
#include "omniloc/kinematics/inverse_kinematics.hpp"
#include "omniloc/kinematics/odometry_sample.hpp"

namespace omniloc::testing {

struct SamplePair {
  OdometrySample previous;
  OdometrySample current;
};

/// Readings at t = 0 and t = 1 s for a rigid motion by `increment` with the steering held.
/// `drive_start` offsets the cumulative wheel angles.
inline SamplePair samplesForIncrement(const Platform& platform, const Increment2& increment,
                                      double drive_start = 0.0) {
  SamplePair pair;
  pair.previous.t_s = 0.0;
  pair.current.t_s = 1.0;
  pair.previous.module_count = pair.current.module_count = platform.moduleCount();
  const Twist2 twist{increment.dx_m, increment.dy_m, increment.dpsi_rad};
  for (int i = 0; i < platform.moduleCount(); ++i) {
    const WheelModule& m = platform.modules[i];
    const ModuleCommand cmd = moduleCommand(m, twist, m.steering_offset_rad);
    pair.previous.steer_rad[i] = pair.current.steer_rad[i] = cmd.angle_rad - m.steering_offset_rad;
    pair.previous.drive_rad[i] = drive_start;
    pair.current.drive_rad[i] = drive_start + cmd.speed_mps / m.wheel_radius_m;
  }
  return pair;
}

}  // namespace omniloc::testing
