// The terms of --noise realistic (docs/simulator.md, "A truth the filter does not share"): each
// makes the error it says, at the size it says, and is off unless asked for.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "omniloc/calibration/tracker_survey_calibration.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/sim/sensor_simulation.hpp"
#include "omniloc/sim/simulator_config.hpp"
#include "support/statistics.hpp"

namespace omniloc {

namespace {

double variance(const std::vector<double>& v) {
  const double m = testing::mean(v);
  double sum = 0.0;
  for (double x : v) {
    sum += (x - m) * (x - m);
  }
  return sum / static_cast<double>(v.size() - 1);
}

/// The band of a sample variance of n normal values around sigma^2 (99.9 %).
void expectVarianceInBand(double measured, double expected, int n) {
  const double dof = n - 1.0;
  EXPECT_GE(measured, expected * testing::chiSquareQuantile(dof, -testing::kZ999) / dof);
  EXPECT_LE(measured, expected * testing::chiSquareQuantile(dof, testing::kZ999) / dof);
}

/// A circle's run with the tracker, from `config`.
SimulatedRunFiles circleRun(SimulatorConfig config, std::uint64_t seed) {
  ScenarioSpec spec;
  spec.kind = "circle";
  spec.radius_m = 1.0;
  config.seed = seed;
  config.simulate_tracker = true;
  return simulateScenario(spec, config);
}

}  // namespace

TEST(RealisticTruth, TermsAreOffUnlessAskedFor) {
  const SimulatorConfig plain;
  EXPECT_EQ(plain.gyro.drift_instability_radps, 0.0);
  EXPECT_EQ(plain.odometry.slip_outlier_probability, 0.0);
  EXPECT_EQ(plain.odometry.radius_error_std, 0.0);
  EXPECT_EQ(plain.tracker.delay_jitter_std_s, 0.0);
  EXPECT_EQ(plain.tracker.noise_correlation_time_s, 0.0);
  EXPECT_EQ(plain.tracker.survey_placement_std_m, 0.0);
  const SimulatorConfig realistic = realisticTruth({});
  EXPECT_EQ(realistic.noise, NoiseLevel::kRealistic);
  EXPECT_GT(realistic.gyro.drift_instability_radps, 0.0);
  EXPECT_DOUBLE_EQ(realistic.tracker.delay_s, 0.185);
  EXPECT_EQ(parseNoiseLevel("realistic"), NoiseLevel::kRealistic);
  EXPECT_EQ(toString(NoiseLevel::kRealistic), "realistic");
  EXPECT_TRUE(systematicErrors(NoiseLevel::kRealistic));
}

TEST(RealisticTruth, TheDriftWandersWithItsStationaryStd) {
  // Hourly mean rates of a Gauss-Markov drift (sigma, tau = 1 h): their differences from one
  // hour to the next have variance 2 sigma^2 f (1 - g), f = 2 (e^-1 + 1 - 1) = 0.7358 the
  // variance of an hour's mean relative to sigma^2 and g the correlation of adjacent means,
  // (1 - e^-1)^2 / f = 0.5431; the white noise adds Vdot_g / 3600 to each mean (negligible).
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;
  config.gyro.drift_instability_radps = 100.0 * M_PI / 180.0 / 3600.0;
  config.odometry_rate_hz = 10.0;  // fewer readings: the drift, not the rate noise, is tested
  constexpr int kHours = 40;
  std::vector<double> hourly;
  for (int seed = 1; seed <= 4; ++seed) {
    config.seed = static_cast<std::uint64_t>(seed);
    const std::vector<GyroSample> log = simulateStandstillGyro(config, kHours / 4 * 3600.0);
    const std::size_t per_hour = 36000;
    for (std::size_t h = 0; (h + 1) * per_hour < log.size(); ++h) {
      double sum = 0.0;
      for (std::size_t k = h * per_hour + 1; k <= (h + 1) * per_hour; ++k) {
        sum += log[k].rate_radps;
      }
      hourly.push_back(sum / per_hour);
    }
  }
  std::vector<double> steps;
  for (std::size_t k = 0; k + 1 < hourly.size(); ++k) {
    if ((k + 1) % 10 != 0) {  // not across two seeds' logs
      steps.push_back(hourly[k + 1] - hourly[k]);
    }
  }
  const double sigma2 = std::pow(config.gyro.drift_instability_radps, 2);
  const double f = 2.0 * std::exp(-1.0);
  const double g = std::pow(1.0 - std::exp(-1.0), 2) / f;
  // The steps overlap (each hour is in two), so the band is that of half as many values.
  const double expected = 2.0 * sigma2 * f * (1.0 - g);
  const int independent = static_cast<int>(steps.size()) / 2;
  const double m = testing::mean(steps);
  double sum = 0.0;
  for (double s : steps) {
    sum += s * s;
  }
  EXPECT_LT(std::abs(m), testing::kZ999 * std::sqrt(expected / independent));
  expectVarianceInBand(sum / static_cast<double>(steps.size()), expected, independent);
}

TEST(RealisticTruth, TrackerNoiseIsColouredAndTheSurveyMeasuresIt) {
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;  // no distortion: the readings' departures are the noise
  config.tracker.noise_correlation_time_s = 0.1;
  const TrackerSurvey survey = simulateTrackerSurvey(config);
  std::vector<SurveyReadings> grid;
  std::vector<SurveyReadings> check;
  for (const SurveyPoint& p : survey.points) {
    (p.check ? check : grid).push_back({p.p_true, p.readings});
  }
  const TrackerSurveyCalibration c = calibrateTrackerSurvey(survey.xs, survey.ys, grid, check);
  // a = exp(-1 / (33 * 0.1)) = 0.7386; the pooled estimate from about 1.7e5 pairs has a std of
  // about (1 - a^2) / sqrt(pairs) < 0.002, plus the bias of taking each point's mean (< 1e-3).
  const double a = std::exp(-1.0 / (config.tracker.rate_hz * 0.1));
  EXPECT_NEAR(c.noise_lag1_correlation, a, 0.01);
  EXPECT_NEAR(noiseCorrelationTime(c.noise_lag1_correlation, c.noise_pairs, 1.0 / 33.0), 0.1,
              0.005);
  // White noise: its lag-1 correlation is not above chance, so no correlation time is claimed.
  config.tracker.noise_correlation_time_s = 0.0;
  const TrackerSurvey white = simulateTrackerSurvey(config);
  grid.clear();
  check.clear();
  for (const SurveyPoint& p : white.points) {
    (p.check ? check : grid).push_back({p.p_true, p.readings});
  }
  const TrackerSurveyCalibration w = calibrateTrackerSurvey(white.xs, white.ys, grid, check);
  EXPECT_LT(std::abs(w.noise_lag1_correlation), testing::kZ999 / std::sqrt(w.noise_pairs));
  EXPECT_EQ(noiseCorrelationTime(w.noise_lag1_correlation, w.noise_pairs, 1.0 / 33.0), 0.0);
}

TEST(RealisticTruth, FixesArriveWithTheirDelayAndItsJitterInOrder) {
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;
  config.tracker.delay_jitter_std_s = 0.002;
  const SimulatedRunFiles run = circleRun(config, 3);
  // Fix j was measured at j / rate: its arrival less that is delay + jitter.
  std::vector<double> late;
  for (std::size_t j = 0; j < run.tracker.size(); ++j) {
    late.push_back(run.tracker[j].t_s - static_cast<double>(j) / config.tracker.rate_hz);
    if (j > 0) {
      ASSERT_GT(run.tracker[j].t_s, run.tracker[j - 1].t_s);
    }
  }
  const int n = static_cast<int>(late.size());
  EXPECT_NEAR(testing::mean(late), config.tracker.delay_s, testing::kZ999 * 0.002 / std::sqrt(n));
  expectVarianceInBand(variance(late), 0.002 * 0.002, n);
}

TEST(RealisticTruth, SlipBurstsKeepTheVarianceAndFattenTheTails) {
  // The contaminated normal: p = 0.02 of the intervals at 5 times the others' std, the variance
  // over all of them Vo |ds|. Kurtosis 3 (1 - p + p k^4) / (1 - p + p k^2)^2 = 17.9.
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;
  config.wheels = WheelMode::kAdmissible;
  config.odometry.slip_outlier_probability = 0.02;
  ScenarioSpec spec;
  spec.kind = "straight";
  spec.length_m = 8.0;
  SimulatorConfig quiet = config;
  quiet.odometry.variance_basis_m2_per_m = 0.0;
  // Per interval of the cruise: the wheel's encoder increment less the slip-free run's.
  std::vector<double> slips;
  for (int seed = 1; seed <= 3; ++seed) {
    config.seed = static_cast<std::uint64_t>(seed);
    quiet.seed = config.seed;
    const SimulatedRun noisy = simulateScenario(spec, config).run;
    const SimulatedRun exact = simulateScenario(spec, quiet).run;
    for (std::size_t k = 400; k + 400 < noisy.odometry.size(); ++k) {
      const double d_noisy = noisy.odometry[k].drive_rad[0] - noisy.odometry[k - 1].drive_rad[0];
      const double d_exact = exact.odometry[k].drive_rad[0] - exact.odometry[k - 1].drive_rad[0];
      slips.push_back(d_noisy - d_exact);
    }
  }
  const double v = variance(slips);
  double fourth = 0.0;
  const double m = testing::mean(slips);
  for (double s : slips) {
    fourth += std::pow(s - m, 4);
  }
  const double kurtosis = fourth / static_cast<double>(slips.size()) / (v * v);
  EXPECT_GT(kurtosis, 8.0);  // a normal's is 3; quantisation adds a little to it
  // The variance: Vo |ds| per interval over the wheel radius squared, quantisation aside.
  const double ds = 0.3 / config.odometry_rate_hz;  // cruise at 0.3 m/s
  const double r = config.platform.modules[0].wheel_radius_m;
  const double expected = config.odometry.variance_basis_m2_per_m * ds / (r * r);
  EXPECT_NEAR(v / expected, 1.0, 0.15);
}

}  // namespace omniloc
