#include "omniloc/kinematics/inverse_kinematics.hpp"

#include <cmath>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

Eigen::Vector2d contactVelocity(const Twist2& twist, const Eigen::Vector2d& p) {
  return {twist.vx_mps - twist.omega_radps * p.y(), twist.vy_mps + twist.omega_radps * p.x()};
}

ModuleCommand moduleCommand(const WheelModule& module, const Twist2& twist,
                            double current_angle_rad) {
  const Eigen::Vector2d v = contactVelocity(twist, module.p_contact_in_platform);
  if (!module.steerable) {
    const double a = module.steering_offset_rad;
    return {a, v.x() * std::cos(a) + v.y() * std::sin(a)};
  }
  const double speed = v.norm();
  if (speed < 1e-9) {
    return {current_angle_rad, 0.0};
  }
  double angle = std::atan2(v.y(), v.x());
  double signed_speed = speed;
  if (std::abs(angleDifference(angle, current_angle_rad)) > 0.5 * kPi) {
    angle += kPi;  // reverse the wheel rather than turn it half way round
    signed_speed = -speed;
  }
  // Keep the angle continuous with the current one (no jump by 2 pi).
  return {current_angle_rad + angleDifference(angle, current_angle_rad), signed_speed};
}

}  // namespace omniloc
