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
  /// The direction of travel in the platform frame [rad, CCW from its x axis]: 0 drives
  /// forward; pi/2 crabs to the left with the heading held (an omnidirectional base). The path's
  /// curvature still turns the platform at speed * curvature.
  double travel_direction_rad = 0.0;
};

/// A sequence of legs, optionally preceded and followed by a standstill. Answers the commanded body twist at
/// any time (zero before the start and after the end).
class MotionPlan {
 public:
  MotionPlan(std::vector<MotionLeg> legs, double standstill_before_s = 0.0,
             double standstill_after_s = 0.0);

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
/// A straight crab: `length_m` in the platform-frame direction `direction_rad`, heading held.
MotionLeg crabLeg(double length_m, double direction_rad, double speed_mps,
                  double acceleration_mps2);
/// The stereo demo's ~60 s commanded motion (thesis Figs. 6.3-6.5): facing the corner where the
/// landmark walls meet, it crabs around a 1 m x 0.8 m rectangle twice, and in each lap turns a
/// full circle on the spot (the landmarks leave the view and come back; the odometry's heading
/// error grows). Stereo runs add a standstill after it, so the final pose is seen at rest.
std::vector<MotionLeg> stereoDemoLegs();
/// Rotate on the spot to face each waypoint, then drive to it in a straight line.
std::vector<MotionLeg> waypointLegs(const Pose2& start, const std::vector<Eigen::Vector2d>& points,
                                    double speed_mps, double acceleration_mps2,
                                    double yaw_rate_radps, double yaw_acceleration_radps2);

}  // namespace omniloc
