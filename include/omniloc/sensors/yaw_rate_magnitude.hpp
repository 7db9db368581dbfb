#pragma once
// |yaw rate| for sizing the gyro's variance (3.16), from the gyro's own past readings.

#include <algorithm>
#include <cmath>

#include "omniloc/sensors/gyro_model.hpp"

namespace omniloc {

/// (3.16) needs |dpsi| of the interval it sizes. The interval's own reading will not do: its
/// noise is as large as the signal at 125 Hz, and a variance computed from it weighs readings
/// that came out small more (the fused heading runs low). This estimate uses only earlier
/// readings, so it is independent of the sample it sizes.
///
/// It is an exponential mean m of the signed corrected rate with time constant tau. A mean lags
/// a changing rate by tau: with 0.25 s, R over-claimed about 2e-5 rad^2 in the final
/// deceleration of the IWC circle, a third of the heading variance left there. But a short mean
/// is noisy, and noise biases |m| upwards (by sqrt(2/pi) sd(m) at zero rate). So the mean's
/// variance v is tracked through the same recursion, v' = (1 - a)^2 v + a^2 var(rate sample),
/// and value() = sqrt(max(m^2 - v, 0)) removes the noise's share of m^2 (Rice's correction;
/// at zero rate it leaves 0.34 sd(m) instead of 0.80 sd(m); at a true rate of sd(m) it runs
/// about 20 % low where |m| runs about 25 % high; well above sd(m) neither is biased).
class YawRateMagnitude {
 public:
  static constexpr double kDefaultTimeConstant_s = 0.05;

  explicit YawRateMagnitude(const GyroParameters& gyro,
                            double time_constant_s = kDefaultTimeConstant_s)
      : gyro_(gyro), tau_s_(time_constant_s) {}

  /// |yaw rate| estimate [rad/s] from the readings added so far.
  double value() const { return std::sqrt(std::max(mean_radps_ * mean_radps_ - variance_, 0.0)); }
  double mean() const { return mean_radps_; }
  /// Variance of mean() from the gyro's noise [rad^2/s^2].
  double meanVariance() const { return variance_; }

  /// One corrected increment dpsi [rad] over dt [s] (> 0); call after using value() for it.
  void add(double dpsi_rad, double dt_s) {
    const double a = std::min(1.0, dt_s / tau_s_);
    const double sample_variance =
        gyroIncrementVariance(gyro_, dt_s, value() * dt_s) / (dt_s * dt_s);
    mean_radps_ += a * (dpsi_rad / dt_s - mean_radps_);
    variance_ = (1.0 - a) * (1.0 - a) * variance_ + a * a * sample_variance;
  }

 private:
  GyroParameters gyro_;
  double tau_s_;
  double mean_radps_ = 0.0;
  double variance_ = 0.0;
};

}  // namespace omniloc
