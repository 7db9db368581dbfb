#pragma once
// A rigid transform of the plane (SE(2)): position and heading of frame b in frame a.

#include <Eigen/Core>

#include "omniloc/geometry/rotation2.hpp"

namespace omniloc {

/// T_a_b maps coordinates in frame b to frame a: p_a = T_a_b * p_b. Frames compose so that
/// inner names cancel: T_world_camera = T_world_platform * T_platform_camera.
/// Position in metres, heading CCW in radians, wrapped into (-pi, pi].
class Pose2 {
 public:
  Pose2() = default;
  Pose2(double x_m, double y_m, double heading_rad)
      : translation_(x_m, y_m), rotation_(heading_rad) {}
  Pose2(const Eigen::Vector2d& translation, const Rotation2& rotation)
      : translation_(translation), rotation_(rotation) {}

  double x() const { return translation_.x(); }
  double y() const { return translation_.y(); }
  double heading() const { return rotation_.angle(); }
  const Eigen::Vector2d& translation() const { return translation_; }
  const Rotation2& rotation() const { return rotation_; }
  /// (x, y, heading) as a vector, for filters.
  Eigen::Vector3d vector() const { return {x(), y(), heading()}; }

  Pose2 operator*(const Pose2& T_b_c) const {
    return {translation_ + rotation_ * T_b_c.translation_, rotation_ * T_b_c.rotation_};
  }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p_b) const {
    return translation_ + rotation_ * p_b;
  }
  Pose2 inverse() const {
    const Rotation2 R_b_a = rotation_.inverse();
    return {-(R_b_a * translation_), R_b_a};
  }
  /// The pose of `other` seen from this one: this^-1 * other.
  Pose2 between(const Pose2& other) const { return inverse() * other; }

 private:
  Eigen::Vector2d translation_ = Eigen::Vector2d::Zero();
  Rotation2 rotation_;
};

}  // namespace omniloc
