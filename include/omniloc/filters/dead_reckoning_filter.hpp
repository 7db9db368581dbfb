#pragma once
// EKF1 of the thesis (4.14): the platform increment from the wheels, corrected by the gyro.

#include "omniloc/filters/ekf_update.hpp"
#include "omniloc/odometry/odometry_model.hpp"

namespace omniloc {

/// One EKF1 cycle. The state is the increment (dPx, dPy, dpsi) over one odometry interval; the
/// time update is the odometry itself (A = 0: nothing carries over between intervals, so
/// x- = the wheels' increment and P- = its covariance, eqs. 3.5-3.7), and the measurement is
/// the gyro's corrected heading increment over the same interval, H = [0 0 1], R = (3.16).
/// The gain comes from odometry.gain_covariance (set it equal to covariance for the textbook
/// filter), the covariance from Joseph's form with the actual one. Returns the fused increment;
/// `report` (optional) receives the innovation and NIS. dz_ddrift_s = dt / Kg, how the corrected
/// gyro increment moves per rad/s of drift error, gives the result's drift_jacobian_s (K times
/// it).
OdometryIncrement fuseGyroIncrement(const OdometryIncrement& odometry, double gyro_dpsi_rad,
                                    double gyro_variance_rad2, EkfUpdate<3, 1>* report = nullptr,
                                    double dz_ddrift_s = 0.0);

/// EKF1 when the odometry's heading cannot be trusted (the wheels fight, see
/// WheelAdmissibility): the translation and its covariance from the wheels, the heading and its
/// variance from the gyro alone, uncorrelated (the two errors come from different sensors).
OdometryIncrement replaceHeadingWithGyro(const OdometryIncrement& odometry, double gyro_dpsi_rad,
                                         double gyro_variance_rad2, double dz_ddrift_s = 0.0);

}  // namespace omniloc
