#pragma once
// Named scenarios of the simulator (the `simulate --scenario` forms) and their start poses.

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "omniloc/sim/motion_plan.hpp"

namespace omniloc {

struct ScenarioSpec {
  std::string kind = "circle";  ///< straight | circle | figure8 | waypoints | standstill
  double length_m = 4.0;        ///< straight
  double radius_m = 1.0;        ///< circle, figure8
  double turns = 1.0;           ///< circle
  double speed_mps = 0.3;
  double acceleration_mps2 = 0.5;
  bool ccw = true;              ///< circle
  double standstill_s = 0.0;    ///< before the motion (the whole run for `standstill`)
  std::vector<Eigen::Vector2d> waypoints;  ///< waypoints, world frame [m]
};

/// Where a scenario starts: inside the thesis's 5 m x 5 m lab, so later sensors (the tracker's
/// surveyed area) see the whole run. Circles are centred at (2.5, 2.5); straights start at
/// (0.5, 2.5) heading +x.
Pose2 scenarioStart(const ScenarioSpec& spec);

/// Throws std::invalid_argument for an unknown kind or unusable numbers.
MotionPlan scenarioPlan(const ScenarioSpec& spec);

YAML::Node scenarioToYaml(const ScenarioSpec& spec);

}  // namespace omniloc
