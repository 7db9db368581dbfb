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

Eigen::Vector2d predictPointInSensor(const Pose2& T_world_platform, const Pose2& T_platform_sensor,
                                     const Eigen::Vector2d& p_target_world,
                                     Eigen::Matrix<double, 2, 3>* J_h_pose) {
  // q = R_wp^T (m - p), the landmark in the platform frame; h = R_ps^T (q - t_ps).
  const Rotation2 R_platform_world = T_world_platform.rotation().inverse();
  const Eigen::Vector2d q = R_platform_world * (p_target_world - T_world_platform.translation());
  const Rotation2 R_sensor_platform = T_platform_sensor.rotation().inverse();
  if (J_h_pose != nullptr) {
    // dh/dp = -R_ps^T R_wp^T; dh/dpsi = R_ps^T dq/dpsi with dq/dpsi = (q_y, -q_x).
    const Eigen::Matrix2d R_sw = (R_sensor_platform * R_platform_world).matrix();
    J_h_pose->leftCols<2>() = -R_sw;
    J_h_pose->col(2) = R_sensor_platform * Eigen::Vector2d(q.y(), -q.x());
  }
  return R_sensor_platform * (q - T_platform_sensor.translation());
}

Eigen::Vector2d predictMeasurement(const Measurement& m, const Pose2& T_world_platform,
                                   Eigen::Matrix<double, 2, 3>* J_h_pose) {
  switch (m.kind) {
    case MeasurementKind::kPositionFix:
      return predictFix(T_world_platform, m.T_platform_sensor.translation(), J_h_pose);
    case MeasurementKind::kRangeBearing:
      return predictRangeBearing(T_world_platform, m.T_platform_sensor, m.p_target_world, J_h_pose);
    case MeasurementKind::kPointInSensor:
      return predictPointInSensor(T_world_platform, m.T_platform_sensor, m.p_target_world,
                                  J_h_pose);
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
