#include "omniloc/sensors/tracker_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "omniloc/calibration/tracker_survey_calibration.hpp"
#include "omniloc/sim/sensor_simulation.hpp"
#include "support/numerical_jacobian.hpp"

namespace omniloc {

namespace {

/// A table measured without noise through `field`.
TrackerGrid gridThrough(const TrackerDistortion& field, double std_m) {
  TrackerGrid grid;
  grid.xs = thesisGridAxis();
  grid.ys = thesisGridAxis();
  for (double y : grid.ys) {
    for (double x : grid.xs) {
      grid.measured.push_back(field.apply({x, y}));
      grid.covariance.push_back(Eigen::Matrix2d::Identity() * std_m * std_m);
    }
  }
  return grid;
}

}  // namespace

TEST(TrackerCalibration, GridPointsMapBackExactly) {
  const TrackerDistortion field;
  const TrackerCalibration table(gridThrough(field, 0.003), 0.0);
  for (double x : {0.0, 1.5, 5.0}) {
    for (double y : {0.5, 2.5, 4.5}) {
      const auto fix = table.correct(field.apply({x, y}));
      ASSERT_TRUE(fix.has_value()) << x << ", " << y;
      EXPECT_NEAR((fix->p_world - Eigen::Vector2d(x, y)).norm(), 0.0, 1e-9);
    }
  }
}

TEST(TrackerCalibration, CutsTheErrorOverTheAreaAtLeastFiveTimes) {
  SimulatorConfig config;  // default noise: distortion and noise
  config.seed = 7;
  const TrackerSurvey survey = simulateTrackerSurvey(config);
  std::vector<SurveyReadings> grid;
  std::vector<SurveyReadings> check;
  for (const SurveyPoint& p : survey.points) {
    (p.check ? check : grid).push_back({p.p_true, p.readings});
  }
  const TrackerSurveyCalibration cal = calibrateTrackerSurvey(survey.xs, survey.ys, grid, check);
  // Independent test positions on a fine lattice, read through the same field (no noise).
  const TrackerCalibration table(cal.grid, 0.0);
  double raw = 0.0;
  double corrected = 0.0;
  int n = 0;
  for (double x = 0.05; x < 5.0; x += 0.1) {
    for (double y = 0.05; y < 5.0; y += 0.1) {
      const Eigen::Vector2d p(x, y);
      const Eigen::Vector2d reading = config.tracker.distortion.apply(p);
      const auto fix = table.correct(reading);
      ASSERT_TRUE(fix.has_value()) << x << ", " << y;
      raw += (reading - p).squaredNorm();
      corrected += (fix->p_world - p).squaredNorm();
      ++n;
    }
  }
  const double rms_raw = std::sqrt(raw / n);
  const double rms_corrected = std::sqrt(corrected / n);
  EXPECT_GT(rms_raw, 0.01);  // the field is worth correcting
  EXPECT_LT(rms_corrected * 5.0, rms_raw) << rms_raw << " " << rms_corrected;
  // The survey's own report agrees (its corrected readings carry the 3 mm noise too).
  EXPECT_LT(cal.rms_corrected_m * 3.0, cal.rms_raw_m);
  EXPECT_GT(cal.residual_std_m, 0.0);
}

TEST(TrackerCalibration, CovarianceIsTheGridCovarianceThroughTheInverseJacobian) {
  const TrackerDistortion field;
  const TrackerGrid grid = gridThrough(field, 0.004);
  const TrackerCalibration table(grid, 0.03);
  const Eigen::Vector2d raw = field.apply({3.2, 1.1});
  const auto fix = table.correct(raw);
  ASSERT_TRUE(fix.has_value());
  const auto corrected = [&](const Eigen::Vector2d& r) { return table.correct(r)->p_world; };
  const Eigen::Matrix2d J = testing::numericalJacobian<2, 2>(corrected, raw, 1e-7);
  const Eigen::Matrix2d expected =
      J * (0.004 * 0.004 * Eigen::Matrix2d::Identity()) * J.transpose() +
      0.03 * 0.03 * Eigen::Matrix2d::Identity();
  EXPECT_TRUE(testing::matricesNear(fix->covariance, expected, 1e-10));
}

TEST(TrackerCalibration, ReadingsOutsideTheSurveyedMeshAreRejected) {
  const TrackerCalibration table(gridThrough(TrackerDistortion{}, 0.003), 0.03);
  EXPECT_FALSE(table.correct({-0.5, 2.5}).has_value());
  EXPECT_FALSE(table.correct({2.5, 5.6}).has_value());
  EXPECT_FALSE(table.correct({std::nan(""), 1.0}).has_value());
}

TEST(TrackerCalibration, RejectsUnusableGrids) {
  TrackerGrid grid = gridThrough(TrackerDistortion{}, 0.003);
  TrackerGrid folded = grid;
  std::swap(folded.measured[8], folded.measured[9]);  // two neighbours exchanged
  EXPECT_THROW(TrackerCalibration(folded, 0.03), std::invalid_argument);
  TrackerGrid missing = grid;
  missing.measured.pop_back();
  EXPECT_THROW(TrackerCalibration(missing, 0.03), std::invalid_argument);
  std::vector<SurveyReadings> points(48);
  EXPECT_THROW(calibrateTrackerSurvey(grid.xs, grid.ys, points, {}), std::invalid_argument);
}

}  // namespace omniloc
