#include "omniloc/kinematics/steering_direction_cache.hpp"

#include <cmath>

#include "omniloc/kinematics/wheel_displacement.hpp"

namespace omniloc {

void SteeringDirectionCache::recompute(const WheelModule& module, int i,
                                       double steer_reading_rad) {
  const double phi = moduleAngle(module, steer_reading_rad);
  direction_[i] = {std::cos(phi), std::sin(phi)};
  reading_rad_[i] = steer_reading_rad;
  chained_[i] = 0;
  valid_[i] = true;
}

}  // namespace omniloc
