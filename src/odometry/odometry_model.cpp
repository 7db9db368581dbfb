#include "omniloc/odometry/odometry_model.hpp"

#include <cmath>
#include <stdexcept>

namespace omniloc {

OdometryModel::OdometryModel(const Platform& platform, KinematicsMethod method,
                             OdometryNoise noise)
    : platform_((platform.validate(), platform)), solver_(platform, method), noise_(noise) {
  if (!std::isfinite(noise.variance_basis_m2_per_m) || noise.variance_basis_m2_per_m < 0.0) {
    throw std::invalid_argument("odometry variance_basis must be a finite number >= 0 [m^2/m]");
  }
}

Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxModules> OdometryModel::incrementJacobian(
    const WheelDisplacements& wheels) const {
  const int n = wheels.module_count;
  const SolutionMatrix& G = solver_.solutionMatrix();
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxModules> J(3, n);
  for (int i = 0; i < n; ++i) {
    J.col(i) = G.col(2 * i) * wheels.direction(2 * i) + G.col(2 * i + 1) * wheels.direction(2 * i + 1);
  }
  return J;
}

OdometryIncrement OdometryModel::increment(const OdometrySample& previous,
                                           const OdometrySample& current) const {
  WheelDisplacements wheels;
  computeWheelDisplacements(platform_, previous, current, wheels);
  OdometryIncrement out;
  out.increment = solver_.solve(wheels.d);
  // C_inc = J C_ds J^T with C_ds = Vo diag(|ds_i|) (3.5-3.7), as a sum of rank-one terms.
  const auto J = incrementJacobian(wheels);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i = 0; i < wheels.module_count; ++i) {
    C.noalias() += (noise_.variance_basis_m2_per_m * std::abs(wheels.rolled_m[i])) * J.col(i) *
                   J.col(i).transpose();
  }
  out.covariance = C;
  return out;
}

}  // namespace omniloc
