#include "omniloc/sim/motion_plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

namespace {

double legLength(const MotionLeg& leg) {
  if (leg.path.empty()) {
    return std::abs(leg.rotation_rad);
  }
  double total = 0.0;
  for (const PathSegment& s : leg.path) {
    total += s.length_m;
  }
  return total;
}

void validateLeg(const MotionLeg& leg) {
  if (!(leg.cruise_speed > 0.0) || !(leg.acceleration > 0.0) || !std::isfinite(leg.cruise_speed) ||
      !std::isfinite(leg.acceleration)) {
    throw std::invalid_argument("motion leg: speed and acceleration must be positive and finite");
  }
  for (const PathSegment& s : leg.path) {
    if (!(s.length_m >= 0.0) || !std::isfinite(s.length_m) || !std::isfinite(s.curvature_per_m)) {
      throw std::invalid_argument("motion leg: segment length must be >= 0 and finite");
    }
  }
}

}  // namespace

MotionPlan::MotionPlan(std::vector<MotionLeg> legs, double standstill_before_s,
                       double standstill_after_s)
    : legs_(std::move(legs)) {
  if (!(standstill_before_s >= 0.0) || !(standstill_after_s >= 0.0)) {
    throw std::invalid_argument("motion plan: standstill must be >= 0 s");
  }
  double t = standstill_before_s;
  for (const MotionLeg& leg : legs_) {
    validateLeg(leg);
    const double length = legLength(leg);
    // Trapezoid, or triangle when the leg is too short to reach cruise speed.
    const double peak = std::min(leg.cruise_speed, std::sqrt(length * leg.acceleration));
    const double accel_s = peak / leg.acceleration;
    const double cruise_s = peak > 0.0 ? (length - peak * accel_s) / peak : 0.0;
    timing_.push_back({t, accel_s, std::max(0.0, cruise_s), peak, length});
    t += 2.0 * accel_s + std::max(0.0, cruise_s);
  }
  duration_ = t + standstill_after_s;
}

Twist2 MotionPlan::twistAt(double t_s) const {
  for (std::size_t k = 0; k < legs_.size(); ++k) {
    const Timing& tm = timing_[k];
    const double tau = t_s - tm.start_s;
    const double leg_s = 2.0 * tm.accel_s + tm.cruise_s;
    if (tau < 0.0 || tau >= leg_s) {
      continue;
    }
    const MotionLeg& leg = legs_[k];
    const double a = leg.acceleration;
    double speed = 0.0;
    double travelled = 0.0;
    if (tau < tm.accel_s) {
      speed = a * tau;
      travelled = 0.5 * a * tau * tau;
    } else if (tau < tm.accel_s + tm.cruise_s) {
      speed = tm.peak;
      travelled = 0.5 * tm.peak * tm.accel_s + tm.peak * (tau - tm.accel_s);
    } else {
      const double left = leg_s - tau;
      speed = a * left;
      travelled = tm.total_length - 0.5 * a * left * left;
    }
    if (leg.path.empty()) {
      return {0.0, 0.0, std::copysign(speed, leg.rotation_rad)};
    }
    double start = 0.0;
    for (const PathSegment& seg : leg.path) {
      if (travelled < start + seg.length_m || &seg == &leg.path.back()) {
        const double c = std::cos(leg.travel_direction_rad);
        const double sn = std::sin(leg.travel_direction_rad);
        return {speed * c, speed * sn, speed * seg.curvature_per_m};
      }
      start += seg.length_m;
    }
  }
  return {};
}

MotionLeg straightLeg(double length_m, double speed_mps, double acceleration_mps2) {
  return {{{length_m, 0.0}}, 0.0, speed_mps, acceleration_mps2};
}

MotionLeg crabLeg(double length_m, double direction_rad, double speed_mps,
                  double acceleration_mps2) {
  MotionLeg leg = straightLeg(length_m, speed_mps, acceleration_mps2);
  leg.travel_direction_rad = direction_rad;
  return leg;
}

std::vector<MotionLeg> stereoDemoLegs() {
  constexpr double kSpeed = 0.25;        // m/s
  constexpr double kAcceleration = 0.4;  // m/s^2
  std::vector<MotionLeg> legs;
  for (int lap = 0; lap < 2; ++lap) {
    legs.push_back(crabLeg(1.0, 0.0, kSpeed, kAcceleration));        // towards the corner
    legs.push_back(crabLeg(0.8, 0.5 * kPi, kSpeed, kAcceleration));  // left
    legs.push_back({{}, 2.0 * kPi, 0.6, 0.8});                       // a full turn on the spot
    legs.push_back(crabLeg(1.0, kPi, kSpeed, kAcceleration));         // back
    legs.push_back(crabLeg(0.8, -0.5 * kPi, kSpeed, kAcceleration));  // right
  }
  return legs;
}

MotionLeg circleLeg(double radius_m, double turns, bool ccw, double speed_mps,
                    double acceleration_mps2) {
  if (!(radius_m > 0.0) || !(turns > 0.0)) {
    throw std::invalid_argument("circle: radius and turns must be positive");
  }
  const double curvature = (ccw ? 1.0 : -1.0) / radius_m;
  return {{{2.0 * kPi * radius_m * turns, curvature}}, 0.0, speed_mps, acceleration_mps2};
}

MotionLeg figureEightLeg(double radius_m, double speed_mps, double acceleration_mps2) {
  if (!(radius_m > 0.0)) {
    throw std::invalid_argument("figure eight: radius must be positive");
  }
  const double lap = 2.0 * kPi * radius_m;
  return {{{lap, 1.0 / radius_m}, {lap, -1.0 / radius_m}}, 0.0, speed_mps, acceleration_mps2};
}

std::vector<MotionLeg> waypointLegs(const Pose2& start, const std::vector<Eigen::Vector2d>& points,
                                    double speed_mps, double acceleration_mps2,
                                    double yaw_rate_radps, double yaw_acceleration_radps2) {
  std::vector<MotionLeg> legs;
  Eigen::Vector2d position = start.translation();
  double heading = start.heading();
  for (const Eigen::Vector2d& target : points) {
    const Eigen::Vector2d delta = target - position;
    const double distance = delta.norm();
    if (distance < 1e-9) {
      continue;
    }
    const double turn = angleDifference(std::atan2(delta.y(), delta.x()), heading);
    if (std::abs(turn) > 1e-9) {
      legs.push_back({{}, turn, yaw_rate_radps, yaw_acceleration_radps2});
    }
    legs.push_back(straightLeg(distance, speed_mps, acceleration_mps2));
    heading += turn;
    position = target;
  }
  return legs;
}

}  // namespace omniloc
