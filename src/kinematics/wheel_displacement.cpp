#include "omniloc/kinematics/wheel_displacement.hpp"

#include <cmath>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/geometry/small_angle.hpp"

namespace omniloc {

bool OdometrySample::allFinite() const {
  if (!std::isfinite(t_s)) {
    return false;
  }
  for (int i = 0; i < module_count; ++i) {
    if (!std::isfinite(drive_rad[i]) || !std::isfinite(steer_rad[i])) {
      return false;
    }
  }
  return true;
}

double moduleAngle(const WheelModule& module, double steer_reading_rad) {
  return module.steerable ? steer_reading_rad + module.steering_offset_rad
                          : module.steering_offset_rad;
}

void computeWheelDisplacements(const Platform& platform, const OdometrySample& previous,
                               const OdometrySample& current, WheelDisplacements& out) {
  const int n = platform.moduleCount();
  out.module_count = n;
  out.d.setZero();
  out.direction.setZero();
  SteeringDirectionCache directions;
  for (int i = 0; i < n; ++i) {
    const ModuleChord chord = moduleChord(platform.modules[i], previous, current, i, directions);
    out.rolled_m[i] = chord.rolled_m;
    out.direction(2 * i) = chord.ux;
    out.direction(2 * i + 1) = chord.uy;
    out.d(2 * i) = chord.rolled_m * chord.ux;
    out.d(2 * i + 1) = chord.rolled_m * chord.uy;
  }
}

}  // namespace omniloc
