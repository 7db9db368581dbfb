#include "omniloc/experiments/scenario.hpp"

#include <stdexcept>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

namespace {
const Eigen::Vector2d kLabCentre{2.5, 2.5};
}

Pose2 scenarioStart(const ScenarioSpec& spec) {
  if (spec.kind == "circle") {
    // Heading +x with the centre to the left (CCW) or right (CW).
    return {kLabCentre.x(), kLabCentre.y() + (spec.ccw ? -spec.radius_m : spec.radius_m), 0.0};
  }
  if (spec.kind == "straight") {
    return {0.5, kLabCentre.y(), 0.0};
  }
  if (spec.kind == "stereo-demo") {
    // Facing the corner (5, 5) where the landmark walls meet, 3-4 m from the landmarks.
    return {2.0, 2.0, 0.25 * kPi};
  }
  return {kLabCentre.x(), kLabCentre.y(), 0.0};
}

MotionPlan scenarioPlan(const ScenarioSpec& spec) {
  const double v = spec.speed_mps;
  const double a = spec.acceleration_mps2;
  std::vector<MotionLeg> legs;
  if (spec.kind == "straight") {
    legs.push_back(straightLeg(spec.length_m, v, a));
  } else if (spec.kind == "circle") {
    legs.push_back(circleLeg(spec.radius_m, spec.turns, spec.ccw, v, a));
  } else if (spec.kind == "figure8") {
    legs.push_back(figureEightLeg(spec.radius_m, v, a));
  } else if (spec.kind == "waypoints") {
    if (spec.waypoints.empty()) {
      throw std::invalid_argument("scenario waypoints: no waypoints given");
    }
    legs = waypointLegs(scenarioStart(spec), spec.waypoints, v, a, 0.5, 1.0);
  } else if (spec.kind == "stereo-demo") {
    legs = stereoDemoLegs();
  } else if (spec.kind != "standstill") {
    throw std::invalid_argument("unknown scenario '" + spec.kind +
                                "' (straight, circle, figure8, waypoints, standstill, stereo-demo)");
  }
  // The stereo demo ends at rest for a few frames: the final pose from the landmarks (5.8.3).
  const double after_s = spec.kind == "stereo-demo" ? 4.0 : 0.0;
  return MotionPlan(std::move(legs), spec.standstill_s, after_s);
}

YAML::Node scenarioToYaml(const ScenarioSpec& spec) {
  YAML::Node node;
  node["kind"] = spec.kind;
  if (spec.kind == "straight") {
    node["length"] = spec.length_m;
  }
  if (spec.kind == "circle" || spec.kind == "figure8") {
    node["radius"] = spec.radius_m;
  }
  if (spec.kind == "circle") {
    node["turns"] = spec.turns;
    node["direction"] = spec.ccw ? "ccw" : "cw";
  }
  node["speed"] = spec.speed_mps;
  node["acceleration"] = spec.acceleration_mps2;
  node["standstill"] = spec.standstill_s;
  for (const Eigen::Vector2d& p : spec.waypoints) {
    YAML::Node point;
    point.push_back(p.x());
    point.push_back(p.y());
    point.SetStyle(YAML::EmitterStyle::Flow);
    node["waypoints"].push_back(point);
  }
  return node;
}

}  // namespace omniloc
