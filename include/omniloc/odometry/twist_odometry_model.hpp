#pragma once
// Velocity odometry as a sensor: a held twist over an interval -> increment and covariance.

#include <Eigen/Core>

#include "omniloc/odometry/odometry_model.hpp"
#include "omniloc/sensors/twist_sample.hpp"

namespace omniloc {

/// The twist odometry's error model, in the spirit of the thesis's (3.4)-(3.8): the variance of
/// an increment grows with the distance driven and the angle turned, not with time (a robot that
/// stands still, or whose logged twist is zero, accumulates no error).
///   var(dx)   = variance_long  |ds|
///   var(dy)   = variance_lat   |ds|
///   var(dpsi) = variance_heading_per_rad |dpsi| + variance_heading_per_m |ds|
/// with ds = sqrt(dx^2 + dy^2) and dpsi the increment's components (after scaling), uncorrelated.
struct TwistNoise {
  double variance_long_m2_per_m = 1e-3;
  double variance_lat_m2_per_m = 1e-4;
  double variance_heading_per_rad = 5e-3;  ///< [rad^2/rad]
  double variance_heading_per_m = 1e-3;    ///< [rad^2/m]
};

/// Systematic errors of the logged twist: true = scale * logged, and the logged twist describes
/// the motion latency_s later than its stamp (> 0: the log leads the motion, as commanded
/// velocities do; < 0: it lags).
struct TwistParameters {
  double scale_linear = 1.0;   ///< applied to vx and vy
  double scale_angular = 1.0;  ///< applied to omega
  /// Relative std of scale_angular's own error (one robot's scale differs from its kind's by
  /// this much): the filter carries it as a state, constant over the run, so the heading's
  /// uncertainty grows with the angle turned squared, and landmarks estimate it. 0: exact.
  /// (Without a gyro only: with one, that state is the gyro drift's error.)
  double scale_angular_std = 0.0;
  double latency_s = 0.0;
  /// Std of the latency's own error [s] (one robot's against its kind's, or its jitter): each
  /// change of the logged twist is then placed in time to within this, an increment error of
  /// (change x latency error) on the interval that ends with it. 0: exact.
  double latency_std_s = 0.0;
  TwistNoise noise;
};

/// Throws std::invalid_argument naming the field when a parameter is out of range.
void validate(const TwistParameters& parameters);

/// The increment of a twist held for dt_s [s] (the SE(2) exponential's tangent, as the wheel
/// odometry's increment: (s_l vx dt, s_l vy dt, s_a omega dt)) with the covariance above, and
/// as its drift_jacobian_s the increment's change per unit relative error of s_a, with the
/// filter's sign (corrected = increment - J epsilon): (0, 0, -s_a omega dt).
OdometryIncrement twistIncrement(const TwistParameters& parameters, const TwistSample& held,
                                 double dt_s);

/// Adds to an increment's covariance the latency error's share (latency_std_s) for a twist that
/// changes from `held` to `next` at the interval's end: sigma^2 (s_l dvx, s_l dvy, s_a domega)^2
/// on the diagonal.
void addLatencyUncertainty(const TwistParameters& parameters, const TwistSample& held,
                           const TwistSample& next, OdometryIncrement& increment);

}  // namespace omniloc
