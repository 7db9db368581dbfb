#include "omniloc/sensors/range_bearing_model.hpp"

#include <cmath>
#include <stdexcept>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

void validate(const RangeBearingSensor& s) {
  const auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!s.T_platform_sensor.vector().allFinite()) {
    throw std::invalid_argument("landmark sensor: mount must be finite");
  }
  if (!positive(s.range_std_m)) {
    throw std::invalid_argument("landmark sensor: range_std must be finite and > 0");
  }
  if (!(s.range_std_per_m >= 0.0) || !std::isfinite(s.range_std_per_m)) {
    throw std::invalid_argument("landmark sensor: range_std_per_m must be finite and >= 0");
  }
  if (!positive(s.bearing_std_rad)) {
    throw std::invalid_argument("landmark sensor: bearing_std must be finite and > 0");
  }
  if (!std::isfinite(s.delay_s) || s.delay_s < 0.0) {
    throw std::invalid_argument("landmark sensor: delay must be finite and >= 0");
  }
  if (!(s.huber_k > 0.0)) {
    throw std::invalid_argument("landmark sensor: huber_k must be > 0 (infinity: off)");
  }
  if (!(s.gate_probability > 0.0 && s.gate_probability < 1.0)) {
    throw std::invalid_argument("landmark sensor: gate_probability must lie in (0, 1)");
  }
}

Eigen::Vector2d predictRangeBearing(const Pose2& T_world_platform, const Pose2& T_platform_sensor,
                                    const Eigen::Vector2d& p_landmark_world,
                                    Eigen::Matrix<double, 2, 3>* J_z_pose) {
  const Eigen::Vector2d mount_world = T_world_platform.rotation() * T_platform_sensor.translation();
  const Eigen::Vector2d p_sensor_world = T_world_platform.translation() + mount_world;
  const Eigen::Vector2d d = p_landmark_world - p_sensor_world;
  const double r2 = d.squaredNorm();
  const double r = std::sqrt(r2);
  const double sensor_heading = T_world_platform.heading() + T_platform_sensor.heading();
  const Eigen::Vector2d z(r, wrapAngle(std::atan2(d.y(), d.x()) - sensor_heading));
  if (J_z_pose != nullptr) {
    // d(p_sensor)/dpsi = dR/dpsi m = (-(R m)_y, (R m)_x); d(d) = -d(p_sensor).
    const Eigen::Vector2d dps_dpsi(-mount_world.y(), mount_world.x());
    const Eigen::RowVector2d dr_dp = -d.transpose() / r;
    const Eigen::RowVector2d db_dp(d.y() / r2, -d.x() / r2);
    J_z_pose->row(0) << dr_dp, dr_dp.dot(dps_dpsi);
    J_z_pose->row(1) << db_dp, db_dp.dot(dps_dpsi) - 1.0;
  }
  return z;
}

}  // namespace omniloc
