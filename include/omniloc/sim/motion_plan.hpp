#pragma once
// Commanded motions: what the platform's controller is asked to drive.

#include <vector>

#include "omniloc/geometry/pose2.hpp"
#include "omniloc/kinematics/inverse_kinematics.hpp"

namespace omniloc {

/// A piece of path with constant curvature, driven with the heading along the path.
struct PathSegment {
  double length_m = 0.0;
  double curvature_per_m = 0.0;  ///< + turns left (CCW), 0 straight
};

/// One rest-to-rest motion with a trapezoidal speed profile: either along a path of segments
/// (speed continuous across them), or a rotation on the spot by `rotation_rad`.
struct MotionLeg {
  std::vector<PathSegment> path;  ///< empty for a rotation on the spot
  double rotation_rad = 0.0;
  double cruise_speed = 0.3;      ///< m/s along the path, or rad/s for a rotation
  double acceleration = 0.5;      ///< m/s^2, or rad/s^2 for a rotation
};

/// A sequence of legs, optionally preceded by a standstill. Answers the commanded body twist at
/// any time (zero before the start and after the end).
class MotionPlan {
 public:
  MotionPlan(std::vector<MotionLeg> legs, double standstill_before_s = 0.0);

  Twist2 twistAt(double t_s) const;
  double duration() const { return duration_; }
  const std::vector<MotionLeg>& legs() const { return legs_; }

 private:
  struct Timing {
    double start_s, accel_s, cruise_s, peak, total_length;
  };
  std::vector<MotionLeg> legs_;
  std::vector<Timing> timing_;
  double duration_ = 0.0;
};

/// Scenario builders. Distances in metres, speeds in m/s, angles in radians.
MotionLeg straightLeg(double length_m, double speed_mps, double acceleration_mps2);
/// `turns` full turns of a circle, CCW if ccw, starting at rest along the platform x axis.
MotionLeg circleLeg(double radius_m, double turns, bool ccw, double speed_mps,
                    double acceleration_mps2);
/// A figure eight: one CCW circle then one CW circle, tangent at the start point.
MotionLeg figureEightLeg(double radius_m, double speed_mps, double acceleration_mps2);
/// Rotate on the spot to face each waypoint, then drive to it in a straight line.
std::vector<MotionLeg> waypointLegs(const Pose2& start, const std::vector<Eigen::Vector2d>& points,
                                    double speed_mps, double acceleration_mps2,
                                    double yaw_rate_radps, double yaw_acceleration_radps2);

}  // namespace omniloc
