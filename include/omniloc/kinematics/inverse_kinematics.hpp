#pragma once
// Platform twist -> each module's steering angle and wheel speed (used by the simulator).

#include <Eigen/Core>

#include "omniloc/platform/platform.hpp"

namespace omniloc {

/// Body-frame velocity of the platform: x forward, y left [m/s], omega CCW [rad/s].
struct Twist2 {
  double vx_mps = 0.0;
  double vy_mps = 0.0;
  double omega_radps = 0.0;
};

struct ModuleCommand {
  double angle_rad = 0.0;  ///< module angle in the platform frame
  double speed_mps = 0.0;  ///< signed ground speed along the module angle
};

/// Velocity of a contact point (eq. 2.1): v_i = (vx - omega * Py_i, vy + omega * Px_i).
Eigen::Vector2d contactVelocity(const Twist2& twist, const Eigen::Vector2d& p_contact_in_platform);

/// Steering angle and speed that realise the twist at one module. The angle is chosen within
/// pi/2 of `current_angle_rad` (reversing the wheel instead of turning it around), and is kept
/// at the current angle when the module barely moves (|v| < 1e-9 m/s). Fixed modules keep their
/// angle and get the velocity's projection on it.
ModuleCommand moduleCommand(const WheelModule& module, const Twist2& twist,
                            double current_angle_rad);

}  // namespace omniloc
