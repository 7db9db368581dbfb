#pragma once
// The yaw gyroscope as a sensor (thesis 3.2): scale, drift, and its two noise terms.

namespace omniloc {

/// One gyro reading: the mean yaw rate over the interval since the previous reading [rad/s],
/// stamped at the end of that interval [s].
struct GyroSample {
  double t_s = 0.0;
  double rate_radps = 0.0;
};

/// dpsi_g = Kg dpsi + drift dt + noise (3.15), var(noise) = Vdot_g dt + Vbar_g |dpsi| (3.16).
struct GyroParameters {
  double scale = 0.9835;     ///< Kg; the correction factor is 1/Kg
  double drift_radps = 0.0;  ///< used when no standstill measures it
  /// Std of drift_radps's own error [rad/s] (a drift taken from a data sheet or an earlier run
  /// is off by some amount): the filter carries it as the drift-error state's variance, so the
  /// heading uncertainty grows with t^2. 0: the configured drift is exact.
  double drift_std_radps = 0.0;
  double time_variance_rad2_per_s = 9.475e-7;  ///< Vdot_g
  double rate_variance_rad2_per_rad = 5e-4;    ///< Vbar_g
};

/// The drift's random walk [rad/s/sqrt(s)] from the thesis's 9 h standstill: the eight hourly
/// drifts spread from -250.7 to -4.6 deg/h, a range that eight normal draws reach at a std of
/// about 86 deg/h. A first-order Gauss-Markov drift with a one-hour correlation time has that
/// spread of hourly means at a stationary std of 100 deg/h (4.85e-4 rad/s), and its short-time
/// random walk is sigma sqrt(2 / tau) = 1.14e-5 rad/s/sqrt(s). Over a 60 s run it adds about
/// 3 mrad of heading std, against 7.5 mrad from Vdot_g; over 2 h without fixes it dominates.
inline constexpr double kThesisDriftRandomWalk = 1.14e-5;

/// Heading increment corrected for drift and scale: (dpsi_g - drift dt) / Kg [rad].
inline double correctedGyroIncrement(const GyroParameters& gyro, double raw_increment_rad,
                                     double drift_radps, double dt_s) {
  return (raw_increment_rad - drift_radps * dt_s) / gyro.scale;
}

/// Variance of a corrected increment over dt (3.16) [rad^2]. The noise is of the raw reading;
/// dividing by Kg scales it by 1/Kg^2.
inline double gyroIncrementVariance(const GyroParameters& gyro, double dt_s, double dpsi_rad) {
  const double raw = gyro.time_variance_rad2_per_s * dt_s +
                     gyro.rate_variance_rad2_per_rad * (dpsi_rad < 0.0 ? -dpsi_rad : dpsi_rad);
  return raw / (gyro.scale * gyro.scale);
}

}  // namespace omniloc
