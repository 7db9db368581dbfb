#pragma once
// Angle helpers. All angles are radians.

#include <cmath>
#include <numbers>

namespace omniloc {

inline constexpr double kPi = std::numbers::pi;

/// Wraps an angle into (-pi, pi]. Exact for inputs already in range.
inline double wrapAngle(double angle_rad) {
  if (angle_rad > -kPi && angle_rad <= kPi) {
    return angle_rad;
  }
  double wrapped = std::remainder(angle_rad, 2.0 * kPi);  // in [-pi, pi]
  if (wrapped <= -kPi) {
    wrapped += 2.0 * kPi;
  }
  return wrapped;
}

/// Smallest signed difference a - b, wrapped into (-pi, pi].
inline double angleDifference(double a_rad, double b_rad) { return wrapAngle(a_rad - b_rad); }

inline constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
inline constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }

}  // namespace omniloc
