#pragma once
// Wheel odometry as a sensor: two encoder readings -> platform increment and its covariance.

#include <Eigen/Core>
#include <array>
#include <optional>

#include "omniloc/kinematics/kinematic_solver.hpp"

namespace omniloc {

/// Random error of the rolled distances (eq. 3.4): var(ds_i) = variance_basis * |ds_i|, with
/// |ds_i| taken as at least one encoder count while any wheel rolls (a wheel that did not tick
/// may still have moved up to a count).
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
  /// The same model evaluated at smoothed distances (when asked for; none: use covariance), for
  /// gains: see RolledDistanceSmoother and ekfUpdate.
  std::optional<Eigen::Matrix3d> gain_covariance;
  /// d(increment) / d(drift error) [s]: how the increment moves when the gyro drift in use is
  /// off by one rad/s (zero when no gyro was fused). EKF2 carries that error as a state.
  Eigen::Vector3d drift_jacobian_s = Eigen::Vector3d::Zero();
};

/// Per-module |ds| smoothed over time. (3.4) evaluates var(ds_i) at the rolled distance, and the
/// measured |ds_i| carries the very slip whose effect the covariance describes: a gain built
/// from it weighs the odometry less exactly when its reading came out large, which biases a
/// fused heading (by about 1 % of the turn with the thesis's gyro). The smoothed value, updated
/// only after use, is independent of the current sample's noise.
/// It smooths the rolling speed |ds_i| / dt and gives it back times the interval asked for: an
/// interval longer than the earlier ones (a gap in the odometry) rolled correspondingly farther.
/// (Smoothing |ds_i| itself gave a 2 s interval the variance of one 8 ms interval, and its gain
/// trusted the odometry 250 times too much.)
class RolledDistanceSmoother {
 public:
  explicit RolledDistanceSmoother(double time_constant_s = 0.25) : tau_s_(time_constant_s) {}
  /// The smoothed |ds_i| over an interval of dt_s [m].
  double value(int i, double dt_s) const { return smoothed_mps_[i] * dt_s; }
  void update(int i, double rolled_m, double dt_s) {
    if (!(dt_s > 0.0)) {
      return;
    }
    const double alpha = dt_s >= tau_s_ ? 1.0 : dt_s / tau_s_;
    const double speed = (rolled_m < 0.0 ? -rolled_m : rolled_m) / dt_s;
    smoothed_mps_[i] += alpha * (speed - smoothed_mps_[i]);
  }

 private:
  double tau_s_;
  std::array<double, kMaxModules> smoothed_mps_{};  ///< smoothed |ds_i| / dt [m/s]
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
  /// The same, also filling gain_covariance from the smoother's distances, then updating it.
  OdometryIncrement increment(const OdometrySample& previous, const OdometrySample& current,
                              SteeringDirectionCache& directions,
                              RolledDistanceSmoother& smoother) const;

  /// d(increment)/d(ds_i) in column i for the given chords (zero past N).
  Eigen::Matrix<double, 3, kMaxModules> incrementJacobian(const WheelDisplacements& wheels) const;

 private:
  template <bool kSmoothed>
  OdometryIncrement compute(const OdometrySample& previous, const OdometrySample& current,
                            SteeringDirectionCache& directions,
                            RolledDistanceSmoother* smoother) const;

  /// d(increment)/d(ds_i) = G_i u_i, u_i the module's chord direction (lambda cos, lambda sin).
  Eigen::Vector3d jacobianColumn(int i, double ux, double uy) const {
    const SolutionMatrix& G = solver_.solutionMatrix();
    return G.col(2 * i) * ux + G.col(2 * i + 1) * uy;
  }

  Platform platform_;
  KinematicSolver solver_;
  OdometryNoise noise_;
  std::array<double, kMaxModules> count_m_{};  ///< rolled distance of one drive count [m]
};

}  // namespace omniloc
