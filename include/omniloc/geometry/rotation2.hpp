#pragma once
// A rotation of the plane, stored as its angle and its cosine/sine pair.

#include <Eigen/Core>
#include <cmath>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

/// R_a_b rotates vectors expressed in frame b into frame a. Angle CCW, radians, in (-pi, pi].
class Rotation2 {
 public:
  Rotation2() = default;
  explicit Rotation2(double angle_rad)
      : angle_(wrapAngle(angle_rad)), cos_(std::cos(angle_)), sin_(std::sin(angle_)) {}

  double angle() const { return angle_; }
  double cos() const { return cos_; }
  double sin() const { return sin_; }

  Eigen::Matrix2d matrix() const {
    Eigen::Matrix2d m;
    m << cos_, -sin_, sin_, cos_;
    return m;
  }

  Eigen::Vector2d operator*(const Eigen::Vector2d& v_b) const {
    return {cos_ * v_b.x() - sin_ * v_b.y(), sin_ * v_b.x() + cos_ * v_b.y()};
  }
  Rotation2 operator*(const Rotation2& R_b_c) const { return Rotation2(angle_ + R_b_c.angle_); }
  Rotation2 inverse() const { return Rotation2(-angle_); }

 private:
  double angle_ = 0.0;
  double cos_ = 1.0;
  double sin_ = 0.0;
};

}  // namespace omniloc
