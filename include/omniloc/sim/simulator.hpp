#pragma once
// The simulator of the reference platform: commanded motion -> wheel modules -> floor -> sensors.

#include <vector>

#include "omniloc/geometry/timed_pose.hpp"
#include "omniloc/kinematics/odometry_sample.hpp"
#include "omniloc/sim/simulator_config.hpp"

namespace omniloc {


/// What a simulated run produced, all at the odometry rate, t = 0 at the start of the plan.
struct SimulatedRun {
  std::vector<OdometrySample> odometry;
  std::vector<TimedPose> groundtruth;
};

/// Deterministic for a given config (seed included). Per physics step: the commanded twist
/// gives each module's steering and speed command (inverse kinematics); the steering servos
/// move (IWC) or are held exactly (AWC); the floor model turns the wheels' actual angles and
/// rolling speeds into the true twist, integrated exactly (SE(2) exp); encoders accumulate the
/// wheel rotation, plus random slip with variance Vo |ds|, and are quantised when sampled.
SimulatedRun simulate(const SimulatorConfig& config, const MotionPlan& plan);

/// The true body twist under the floor model for wheels at `angles_rad` rolling at
/// `rolling_speed_mps` along them (exact for admissible configurations).
Twist2 floorTwist(const Platform& platform, const FloorModel& floor, const double* angles_rad,
                  const double* rolling_speed_mps);

}  // namespace omniloc
