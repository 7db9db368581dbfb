#include "omniloc/sensors/yaw_rate_magnitude.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace omniloc {
namespace {

constexpr double kDt = 0.008;  // 125 Hz, the reference gyro

/// Feeds n corrected increments of a constant true rate with the noise of (3.16) and returns
/// the mean of value() over them (after a settling second).
double meanValueAtConstantRate(const GyroParameters& gyro, double rate_radps, int n,
                               double* sd_of_mean_rate = nullptr,
                               double* mean_uncorrected = nullptr) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> unit(0.0, 1.0);
  YawRateMagnitude magnitude(gyro);
  const double dpsi = rate_radps * kDt;
  const double sd = std::sqrt(gyroIncrementVariance(gyro, kDt, dpsi));
  double sum = 0.0;
  double sum_abs = 0.0;  // |mean| without Rice's correction
  int used = 0;
  for (int k = 0; k < n; ++k) {
    magnitude.add(dpsi + sd * unit(rng), kDt);
    if (k >= 125) {
      sum += magnitude.value();
      sum_abs += std::abs(magnitude.mean());
      ++used;
    }
  }
  if (sd_of_mean_rate != nullptr) {
    *sd_of_mean_rate = std::sqrt(magnitude.meanVariance());
  }
  if (mean_uncorrected != nullptr) {
    *mean_uncorrected = sum_abs / used;
  }
  return sum / used;
}

}  // namespace

TEST(YawRateMagnitude, TracksTheMeansVarianceExactly) {
  // Steady state of v' = (1-a)^2 v + a^2 s2 is a s2 / (2 - a); with zero rate s2 is the
  // time term alone.
  GyroParameters gyro;
  YawRateMagnitude magnitude(gyro);
  for (int k = 0; k < 2000; ++k) {
    magnitude.add(0.0, kDt);
  }
  const double a = kDt / YawRateMagnitude::kDefaultTimeConstant_s;
  const double s2 = gyroIncrementVariance(gyro, kDt, 0.0) / (kDt * kDt);
  EXPECT_NEAR(magnitude.meanVariance(), a * s2 / (2.0 - a), 1e-12 * s2);
}

TEST(YawRateMagnitude, IsNearlyUnbiasedAtTheCircleRate) {
  // 0.3 m/s on R = 1.75 m. Rice's correction leaves a bias of about -v / (2 |rate|) (second
  // order); the mean over n samples of a mean with time constant tau has about
  // n dt / (2 tau) independent values. Tolerance: that bias plus 4 standard errors.
  const GyroParameters gyro;
  const double rate = 0.3 / 1.75;
  const int n = 125 * 600;
  double sd = 0.0;
  const double mean = meanValueAtConstantRate(gyro, rate, n, &sd);
  const double independent = n * kDt / (2.0 * YawRateMagnitude::kDefaultTimeConstant_s);
  EXPECT_NEAR(mean, rate, sd * sd / (2.0 * rate) + 4.0 * sd / std::sqrt(independent));
}

TEST(YawRateMagnitude, RiceCorrectionIsNoWorseWhereTheRateIsAsSmallAsTheNoise) {
  // At the circle rate |mean| is unbiased to second order and the correction does not matter
  // (the test above); at zero rate it removes most of the noise floor (the test below). In
  // between, at a true rate of sd(mean), |mean| runs high (a folded normal: measured +26 %) and
  // the corrected value low (-21 %): the correction must not be the worse of the two there.
  const GyroParameters gyro;
  double sd = 0.0;
  meanValueAtConstantRate(gyro, 0.003, 1000, &sd);  // sd(mean) near that rate
  const double rate = sd;
  double uncorrected = 0.0;
  const double corrected = meanValueAtConstantRate(gyro, rate, 125 * 600, &sd, &uncorrected);
  EXPECT_GT(uncorrected, rate * 1.1);  // the bias the correction is for
  EXPECT_LT(corrected, rate);
  EXPECT_LT(std::abs(corrected - rate), uncorrected - rate)
      << "rate " << rate << " corrected " << corrected << " uncorrected " << uncorrected;
}

TEST(YawRateMagnitude, RemovesMostOfTheNoiseFloorAtZeroRate) {
  // On a straight the true rate is 0, and |mean| alone would claim sqrt(2/pi) sd = 0.80 sd.
  // The corrected value has expectation 0.34 sd; allow 0.45 sd.
  const GyroParameters gyro;
  double sd = 0.0;
  const double mean = meanValueAtConstantRate(gyro, 0.0, 125 * 600, &sd);
  EXPECT_LT(mean, 0.45 * sd);
}

TEST(YawRateMagnitude, LagsARampByItsTimeConstant) {
  // Noise-free: the exponential mean of a ramp settles tau behind it.
  GyroParameters gyro;
  gyro.time_variance_rad2_per_s = 0.0;
  gyro.rate_variance_rad2_per_rad = 0.0;
  YawRateMagnitude magnitude(gyro);
  const double slope = -0.3;  // rad/s^2, a deceleration
  double rate = 0.5;
  for (int k = 0; k < 125; ++k) {
    rate += slope * kDt;
    magnitude.add(rate * kDt, kDt);
  }
  const double tau = YawRateMagnitude::kDefaultTimeConstant_s;
  // A discrete mean with a = dt / tau lags by (1 - a) / a steps.
  const double lag_s = (1.0 - kDt / tau) / (kDt / tau) * kDt;
  EXPECT_NEAR(magnitude.value(), rate - slope * lag_s, 1e-9);
  EXPECT_LT(lag_s, tau);
}

}  // namespace omniloc
