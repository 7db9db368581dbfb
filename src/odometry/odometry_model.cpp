#include "omniloc/odometry/odometry_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace omniloc {

OdometryModel::OdometryModel(const Platform& platform, KinematicsMethod method, OdometryNoise noise)
    : platform_((platform.validate(), platform)), solver_(platform, method), noise_(noise) {
  for (int i = 0; i < platform_.moduleCount(); ++i) {
    const WheelModule& module = platform_.modules[i];
    count_m_[i] = module.driveQuantumRad() * module.wheel_radius_m;
  }
  if (!std::isfinite(noise.variance_basis_m2_per_m) || noise.variance_basis_m2_per_m < 0.0) {
    throw std::invalid_argument("odometry variance_basis must be a finite number >= 0 [m^2/m]");
  }
  const double rho_min = -1.0 / std::max(1, platform.moduleCount() - 1);
  if (!(noise.wheel_correlation >= rho_min && noise.wheel_correlation <= 1.0)) {
    throw std::invalid_argument("odometry wheel_correlation must be within [" +
                                std::to_string(rho_min) + ", 1]");
  }
}

Eigen::Matrix<double, 3, kMaxModules> OdometryModel::incrementJacobian(
    const WheelDisplacements& wheels) const {
  Eigen::Matrix<double, 3, kMaxModules> J = Eigen::Matrix<double, 3, kMaxModules>::Zero();
  for (int i = 0; i < wheels.module_count; ++i) {
    J.col(i) = jacobianColumn(i, wheels.direction(2 * i), wheels.direction(2 * i + 1));
  }
  return J;
}

OdometryIncrement OdometryModel::increment(const OdometrySample& previous,
                                           const OdometrySample& current) const {
  SteeringDirectionCache directions;
  return increment(previous, current, directions);
}

OdometryIncrement OdometryModel::increment(const OdometrySample& previous,
                                           const OdometrySample& current,
                                           SteeringDirectionCache& directions) const {
  return compute<false>(previous, current, directions, nullptr);
}

OdometryIncrement OdometryModel::increment(const OdometrySample& previous,
                                           const OdometrySample& current,
                                           SteeringDirectionCache& directions,
                                           RolledDistanceSmoother& smoother) const {
  return compute<true>(previous, current, directions, &smoother);
}

template <bool kSmoothed>
OdometryIncrement OdometryModel::compute(const OdometrySample& previous,
                                         const OdometrySample& current,
                                         SteeringDirectionCache& directions,
                                         RolledDistanceSmoother* smoother) const {
  // The chords are d_i = ds_i u_i, so G d = sum_i J_i ds_i with J_i = G_i u_i: one pass per
  // module yields the increment, its Jacobian column and its covariance term
  // C_inc = J C_ds J^T, C_ds = Vo diag(|ds_i|) (3.5-3.7), without forming d.
  Eigen::Vector3d increment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  // With correlation rho: C = (1 - rho) sum_i v_i J_i J_i^T + rho g g^T, g = sum_i sqrt(v_i) J_i.
  const double rho = noise_.wheel_correlation;
  Eigen::Vector3d common = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C_gain = Eigen::Matrix3d::Zero();
  Eigen::Vector3d common_gain = Eigen::Vector3d::Zero();
  // A wheel that did not tick while another did may have rolled up to one encoder count
  // unseen: its variance is taken at one count, not at zero (which would claim it exact). With
  // no wheel turning the platform stands, and the zero increment is exact.
  bool rolled = false;
  for (int i = 0; i < platform_.moduleCount(); ++i) {
    rolled |= current.drive_rad[i] != previous.drive_rad[i];
  }
  const double floor_scale = rolled ? 1.0 : 0.0;
  for (int i = 0; i < platform_.moduleCount(); ++i) {
    const ModuleChord chord = moduleChord(platform_.modules[i], previous, current, i, directions);
    const Eigen::Vector3d J_i = jacobianColumn(i, chord.ux, chord.uy);
    increment.noalias() += J_i * chord.rolled_m;
    const double v_i = noise_.variance_basis_m2_per_m *
                       std::max(std::abs(chord.rolled_m), floor_scale * count_m_[i]);
    C.noalias() += v_i * J_i * J_i.transpose();
    if (rho != 0.0) {
      common.noalias() += std::sqrt(v_i) * J_i;
    }
    if constexpr (kSmoothed) {
      const double g_i =
          noise_.variance_basis_m2_per_m * smoother->value(i, current.t_s - previous.t_s);
      C_gain.noalias() += g_i * J_i * J_i.transpose();
      if (rho != 0.0) {
        common_gain.noalias() += std::sqrt(g_i) * J_i;
      }
      smoother->update(i, chord.rolled_m, current.t_s - previous.t_s);
    }
  }
  if (rho != 0.0) {
    C = (1.0 - rho) * C + rho * common * common.transpose();
    C_gain = (1.0 - rho) * C_gain + rho * common_gain * common_gain.transpose();
  }
  OdometryIncrement out;
  out.increment = Increment2::fromVector(increment);
  out.covariance = C;
  if constexpr (kSmoothed) {
    out.gain_covariance = C_gain;
  }
  return out;
}

}  // namespace omniloc
