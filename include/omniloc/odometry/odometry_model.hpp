#pragma once
// Wheel odometry as a sensor: two encoder readings -> platform increment and its covariance.

#include <Eigen/Core>

#include "omniloc/kinematics/kinematic_solver.hpp"

namespace omniloc {

/// Random error of the rolled distances (eq. 3.4): var(ds_i) = variance_basis * |ds_i|.
/// The thesis took the wheels as independent (3.5); its own data said they are not (Tables 3.1,
/// 3.2). wheel_correlation rho gives every pair of wheels the correlation rho:
/// C_ds = Vo D^1/2 ((1 - rho) I + rho 1 1^T) D^1/2, D = diag(|ds_i|). rho = 0 is (3.5); it must
/// lie in [-1/(N-1), 1] for C_ds to be a covariance.
struct OdometryNoise {
  double variance_basis_m2_per_m = 1.4e-4;  ///< Vo [m^2/m], the thesis's implemented value
  double wheel_correlation = 0.0;           ///< rho, common-mode correlation between wheels
};

struct OdometryIncrement {
  Increment2 increment;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of (dPx, dPy, dpsi)
};

/// Eqs. (2.6) and (3.4)-(3.7). The chord of each wheel is linear in its rolled distance, and
/// both solutions are linear in the chords, so the Jacobian of the increment with respect to
/// the rolled distances is exact: column i is G * (partial chord / partial ds_i). That gives the
/// LSQ covariance as easily as the averaging one (the thesis derived only the latter).
class OdometryModel {
 public:
  OdometryModel(const Platform& platform, KinematicsMethod method, OdometryNoise noise);

  const Platform& platform() const { return platform_; }
  KinematicsMethod method() const { return solver_.method(); }
  const OdometryNoise& noise() const { return noise_; }

  /// Increment and covariance between two readings of the same platform. No allocation.
  OdometryIncrement increment(const OdometrySample& previous, const OdometrySample& current) const;
  /// The same, reusing the module directions of the previous call: the per-sample path of a
  /// filter, which keeps one cache for the life of its platform.
  OdometryIncrement increment(const OdometrySample& previous, const OdometrySample& current,
                              SteeringDirectionCache& directions) const;

  /// d(increment)/d(ds_i) in column i for the given chords (zero past N).
  Eigen::Matrix<double, 3, kMaxModules> incrementJacobian(const WheelDisplacements& wheels) const;

 private:
  /// d(increment)/d(ds_i) = G_i u_i, u_i the module's chord direction (lambda cos, lambda sin).
  Eigen::Vector3d jacobianColumn(int i, double ux, double uy) const {
    const SolutionMatrix& G = solver_.solutionMatrix();
    return G.col(2 * i) * ux + G.col(2 * i + 1) * uy;
  }

  Platform platform_;
  KinematicSolver solver_;
  OdometryNoise noise_;
};

}  // namespace omniloc
