#include "omniloc/filters/dead_reckoning_filter.hpp"

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

OdometryIncrement fuseGyroIncrement(const OdometryIncrement& odometry, double gyro_dpsi_rad,
                                    double gyro_variance_rad2, EkfUpdate<3, 1>* report,
                                    double dz_ddrift_s) {
  OdometryIncrement fused = odometry;
  const Eigen::Matrix<double, 1, 3> H(0.0, 0.0, 1.0);
  const Eigen::Matrix<double, 1, 1> nu(angleDifference(gyro_dpsi_rad, odometry.increment.dpsi_rad));
  const Eigen::Matrix<double, 1, 1> R(gyro_variance_rad2);
  const EkfUpdate<3, 1> update =
      ekfUpdate<3, 1>(fused.covariance, odometry.gain_covariance.value_or(odometry.covariance), nu,
                      H, R, std::numeric_limits<double>::infinity());
  if (update.accepted) {
    fused.increment = Increment2::fromVector(odometry.increment.vector() + update.correction);
    fused.drift_jacobian_s = update.gain * dz_ddrift_s;
  }
  if (report != nullptr) {
    *report = update;
  }
  return fused;
}

OdometryIncrement replaceHeadingWithGyro(const OdometryIncrement& odometry, double gyro_dpsi_rad,
                                         double gyro_variance_rad2, double dz_ddrift_s) {
  OdometryIncrement fused = odometry;
  fused.increment.dpsi_rad = gyro_dpsi_rad;
  fused.covariance.row(2).setZero();
  fused.covariance.col(2).setZero();
  fused.covariance(2, 2) = gyro_variance_rad2;
  fused.gain_covariance.reset();
  fused.drift_jacobian_s = Eigen::Vector3d(0.0, 0.0, dz_ddrift_s);
  return fused;
}

}  // namespace omniloc
