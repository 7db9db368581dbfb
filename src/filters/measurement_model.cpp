#include "omniloc/filters/measurement_model.hpp"

#include "omniloc/geometry/angle.hpp"
#include "omniloc/sensors/range_bearing_model.hpp"

namespace omniloc {

Eigen::Vector2d predictFix(const Pose2& T_world_platform, const Eigen::Vector2d& lever_arm,
                           Eigen::Matrix<double, 2, 3>* H) {
  const Eigen::Vector2d lever_world = T_world_platform.rotation() * lever_arm;
  if (H != nullptr) {
    // dh/dpsi = dR/dpsi l = (-(R l)_y, (R l)_x).
    *H << 1.0, 0.0, -lever_world.y(), 0.0, 1.0, lever_world.x();
  }
  return T_world_platform.translation() + lever_world;
}

Eigen::Vector2d predictMeasurement(const Measurement& m, const Pose2& T_world_platform,
                                   Eigen::Matrix<double, 2, 3>* J_h_pose) {
  switch (m.kind) {
    case MeasurementKind::kPositionFix:
      return predictFix(T_world_platform, m.T_platform_sensor.translation(), J_h_pose);
    case MeasurementKind::kRangeBearing:
      return predictRangeBearing(T_world_platform, m.T_platform_sensor, m.p_target_world, J_h_pose);
  }
  return Eigen::Vector2d::Zero();
}

Eigen::Vector2d measurementResidual(const Measurement& m, const Eigen::Vector2d& h) {
  Eigen::Vector2d nu = m.z - h;
  if (m.kind == MeasurementKind::kRangeBearing) {
    nu.y() = wrapAngle(nu.y());
  }
  return nu;
}

}  // namespace omniloc
