#pragma once
// Vo, and the wheels' correlation, from repeated runs with measured end poses (thesis 3.1,
// eq. 3.12, Tables 3.1 and 3.2).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "omniloc/calibration/error_moments.hpp"

namespace omniloc {

/// One run: its end-pose error (true minus dead reckoning, platform frame: e_long, e_lat, e_psi)
/// and the dead reckoning's final covariance in the same frame for two unit noise models:
/// Vo = 1 with independent wheels, and Vo = 1 with fully common-mode wheels. The model's
/// covariance for (Vo, rho) is then Vo ((1 - rho) P_independent + rho P_common), exactly, because
/// the propagation is linear in the increment covariance.
struct OdometryRun {
  std::string series;  ///< runs of one series share track, speed and direction
  bool straight = false;
  double distance_m = 0.0;  ///< path length driven
  Eigen::Vector3d end_error = Eigen::Vector3d::Zero();
  Eigen::Matrix3d P_independent = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d P_common = Eigen::Matrix3d::Zero();
};

struct OdometrySeriesResult {
  std::string series;
  int runs = 0;
  bool straight = false;
  double distance_m = 0.0;
  ErrorMoments e_long, e_lat, e_psi;  ///< Appendix A, Table 3.1 layout
  /// Vo from each axis: pooled m2 over the model's unit variance (for a straight this is
  /// (3.12): 4 m2_x / ds, 48 w^2 m2_y / ds^3, 16 w^2 m2_psi / ds, with the filter's own Jacobians).
  Eigen::Vector3d Vo_axis = Eigen::Vector3d::Zero();
  /// The model's variances beside the measured m2 (Table 3.2 layout): with the calibrated Vo and
  /// independent wheels, and with the fitted correlated model.
  Eigen::Vector3d measured_m2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d model_independent = Eigen::Vector3d::Zero();
  Eigen::Vector3d model_correlated = Eigen::Vector3d::Zero();
};

struct OdometryCalibration {
  std::vector<OdometrySeriesResult> series;
  double Vo = 0.0;      ///< the thesis's choice: from the lateral moments (pooled over all runs)
  double Vo_long = 0.0;
  double Vo_lat = 0.0;
  double Vo_psi = 0.0;
  /// The correlated model fitted to all three axes of all series: Vo_correlated and rho.
  double Vo_correlated = 0.0;
  double wheel_correlation = 0.0;
};

/// Throws std::invalid_argument for fewer than 2 runs in a series, or a series with no variance
/// in the model (a standstill).
OdometryCalibration calibrateOdometry(const std::vector<OdometryRun>& runs, int module_count);

}  // namespace omniloc
