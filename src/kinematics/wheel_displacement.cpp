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
  out.d.resize(2 * n);
  out.direction.resize(2 * n);
  for (int i = 0; i < n; ++i) {
    const WheelModule& module = platform.modules[i];
    const double rolled = module.wheel_radius_m * (current.drive_rad[i] - previous.drive_rad[i]);
    const double phi_start = moduleAngle(module, previous.steer_rad[i]);
    const double dphi = angleDifference(moduleAngle(module, current.steer_rad[i]), phi_start);
    const double phi_mean = phi_start + 0.5 * dphi;
    const double lambda = sinc(0.5 * dphi);
    const double ux = lambda * std::cos(phi_mean);
    const double uy = lambda * std::sin(phi_mean);
    out.rolled_m[i] = rolled;
    out.direction(2 * i) = ux;
    out.direction(2 * i + 1) = uy;
    out.d(2 * i) = rolled * ux;
    out.d(2 * i + 1) = rolled * uy;
  }
}

}  // namespace omniloc
