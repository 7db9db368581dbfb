#pragma once
// A rotation of the plane, stored as its angle and its cosine/sine pair.

#include <Eigen/Core>
#include <cmath>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/geometry/small_angle.hpp"

namespace omniloc {

/// R_a_b rotates vectors expressed in frame b into frame a. Angle CCW, radians, in (-pi, pi].
class Rotation2 {
 public:
  Rotation2() = default;
  explicit Rotation2(double angle_rad)
      : angle_(wrapAngle(angle_rad)), cos_(std::cos(angle_)), sin_(std::sin(angle_)) {}

  /// A rotation whose cosine and sine are known already (for example by composing two known
  /// rotations), saving the library calls. (c, s) must be the cosine and sine of angle_rad to
  /// rounding; it is renormalised by one Newton step of 1/sqrt (exact when |c, s| = 1 + O(eps)),
  /// so composing many steps cannot drift off the unit circle.
  static Rotation2 fromAngleAndUnit(double angle_rad, double c, double s) {
    Rotation2 r;
    const double inverse_norm = 1.5 - 0.5 * (c * c + s * s);
    r.angle_ = wrapAngle(angle_rad);
    r.cos_ = c * inverse_norm;
    r.sin_ = s * inverse_norm;
    return r;
  }

  /// This rotation turned further by delta_rad: the cosine and sine composed with delta's
  /// (a series for small angles, see arcTerms) instead of recomputed from the sum, which saves
  /// the library calls when a filter corrects a heading by a small amount.
  Rotation2 turnedBy(double delta_rad) const {
    const ArcTerms d = arcTerms(delta_rad);
    return fromAngleAndUnit(angle_ + delta_rad, d.cos * cos_ - d.sin * sin_,
                            d.sin * cos_ + d.cos * sin_);
  }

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
