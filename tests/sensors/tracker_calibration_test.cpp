#include "omniloc/sensors/tracker_calibration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "omniloc/calibration/tracker_survey_calibration.hpp"
#include "omniloc/sim/sensor_simulation.hpp"
#include "support/numerical_jacobian.hpp"
#include "support/statistics.hpp"
#include "support/tracker_fixtures.hpp"

namespace omniloc {

namespace {

/// A table measured without noise through `field`.
TrackerGrid gridThrough(const TrackerDistortion& field, double std_m) {
  return testing::thesisGridThrough([&field](const Eigen::Vector2d& p) { return field.apply(p); },
                                    std_m * std_m);
}

/// An undistorted field read with 4 mm noise, each mean from 100 readings (off by 0.4 mm).
TrackerGrid undistortedGrid100() {
  TrackerDistortion none;
  none.scale_error = 0.0;
  none.rotation_rad = 0.0;
  none.source_scale = 0.0;
  TrackerGrid grid = gridThrough(none, 0.004);
  grid.readings.assign(grid.measured.size(), 100);
  return grid;
}

/// The lab's survey of `config`'s field, split into grid and check points and calibrated
/// (without its check points when with_check_points is false).
TrackerSurveyCalibration calibrateSimulatedSurvey(const SimulatorConfig& config,
                                                  bool with_check_points = true) {
  const TrackerSurvey survey = simulateTrackerSurvey(config);
  std::vector<SurveyReadings> grid;
  std::vector<SurveyReadings> check;
  for (const SurveyPoint& p : survey.points) {
    (p.check ? check : grid).push_back({p.p_true, p.readings});
  }
  if (!with_check_points) {
    check.clear();
  }
  return calibrateTrackerSurvey(survey.xs, survey.ys, grid, check);
}

/// The centre of every cell of the thesis's grid, and whether the cell lies along a wall (one
/// of the 0.5 m rows or columns at the edge).
struct CellCentre {
  Eigen::Vector2d p;
  bool wall;
};
std::vector<CellCentre> thesisCellCentres() {
  const std::vector<double> axis = thesisGridAxis();
  std::vector<CellCentre> centres;
  for (std::size_t i = 0; i + 1 < axis.size(); ++i) {
    for (std::size_t j = 0; j + 1 < axis.size(); ++j) {
      centres.push_back({{0.5 * (axis[i] + axis[i + 1]), 0.5 * (axis[j] + axis[j + 1])},
                         i == 0 || j == 0 || i + 2 == axis.size() || j + 2 == axis.size()});
    }
  }
  return centres;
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
  const TrackerSurveyCalibration cal = calibrateSimulatedSurvey(config);
  // Independent test positions on a fine lattice, read through the same field (no noise).
  const TrackerCalibration table(cal.grid, 0.0);
  const TrackerCalibration bilinear(cal.grid, 0.0,
                                    {ResidualShape::kUniform, TrackerInterpolation::kBilinear});
  double raw = 0.0;
  double corrected = 0.0;
  double corrected_bilinear = 0.0;
  int n = 0;
  for (double x = 0.05; x < 5.0; x += 0.1) {
    for (double y = 0.05; y < 5.0; y += 0.1) {
      const Eigen::Vector2d p(x, y);
      const Eigen::Vector2d reading = config.tracker.distortion.apply(p);
      const auto fix = table.correct(reading);
      ASSERT_TRUE(fix.has_value()) << x << ", " << y;
      raw += (reading - p).squaredNorm();
      corrected += (fix->p_world - p).squaredNorm();
      corrected_bilinear += (bilinear.correct(reading)->p_world - p).squaredNorm();
      ++n;
    }
  }
  const double rms_raw = std::sqrt(raw / n);
  const double rms_corrected = std::sqrt(corrected / n);
  EXPECT_GT(rms_raw, 0.01);  // the field is worth correcting
  EXPECT_LT(rms_corrected * 5.0, rms_raw) << rms_raw << " " << rms_corrected;
  // The thesis's bilinear table passes too; the curvature correction, from the same survey,
  // leaves a small fraction of its error (the rest is the survey's own noise in the means).
  const double rms_bilinear = std::sqrt(corrected_bilinear / n);
  EXPECT_LT(rms_bilinear * 5.0, rms_raw);
  EXPECT_LT(rms_corrected * 2.0, rms_bilinear) << rms_bilinear << " " << rms_corrected;
  // The survey's own report agrees (its corrected readings carry the 3 mm noise too).
  EXPECT_LT(cal.rms_corrected_m * 3.0, cal.rms_raw_m);
  EXPECT_GT(cal.residual_std_m, 0.0);
}

TEST(TrackerCalibration, ResidualStdVanishesAtSurveyPointsAndIsTheGivenStdAtCellCentres) {
  const TrackerDistortion field;
  const double std_m = 1e-3;
  const TrackerCalibration table(gridThrough(field, 0.003), std_m);
  const std::vector<double> axis = thesisGridAxis();
  for (double x : axis) {
    for (double y : axis) {
      const auto fix = table.correct(field.apply({x, y}));
      ASSERT_TRUE(fix.has_value());
      EXPECT_NEAR(fix->systematic_std_m, 0.0, 1e-7) << x << ", " << y;
    }
  }
  double sum2 = 0.0;
  int n = 0;
  for (const CellCentre& centre : thesisCellCentres()) {
    const auto fix = table.correct(field.apply(centre.p));
    ASSERT_TRUE(fix.has_value());
    sum2 += fix->systematic_std_m * fix->systematic_std_m;
    ++n;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), std_m, 1e-5 * std_m);  // the centres found by inversion
  // Every cell's centre has the same std, whatever the cell's size; mid-edge it is sqrt(1/2)
  // of that ((1/4)^2 of one axis against (1/4)^2 + (1/4)^2).
  const auto inner = table.correct(field.apply({2.0, 2.0}));
  const auto corner = table.correct(field.apply({0.25, 0.25}));
  EXPECT_NEAR(inner->systematic_std_m / corner->systematic_std_m, 1.0, 1e-4);
  EXPECT_NEAR(table.correct(field.apply({2.0, 1.5}))->systematic_std_m, std_m * std::sqrt(0.5),
              1e-4 * std_m);
  const TrackerCalibration uniform(gridThrough(field, 0.003), std_m, {ResidualShape::kUniform});
  EXPECT_DOUBLE_EQ(uniform.correct(field.apply({0.5, 0.5}))->systematic_std_m, std_m);
}

TEST(TrackerCalibration, ResidualStdFitsSmallAndLargeCellsAlike) {
  // The thesis's grid has 0.5 m cells along the walls and 1 m cells inside. Interpolation
  // error grows with h^2 in a field of even curvature, but a lab's metal sits in its walls,
  // where the field bends most: over simulated labs the tables' actual residual at the cell
  // centres is about the same in both kinds of cell (0.16-0.29 mm with the curvature
  // correction), and an h^2 scaling claimed twice the variance inside and half along the
  // walls. Required: the mean of e^2 / sigma^2 at the centres within a factor 2 of 1 for
  // each kind (measured over 60 labs: 0.71 inside, 1.24 along the walls).
  double inner = 0.0;
  double outer = 0.0;
  int inner_n = 0;
  int outer_n = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    SimulatorConfig config;
    config.seed = seed;
    config.tracker.distortion.sources = randomDistortionSources(seed);  // lab `seed`
    config.tracker.distortion.sources_from_seed = false;
    const TrackerSurveyCalibration cal = calibrateSimulatedSurvey(config);
    const TrackerCalibration table = tableFromSurvey(cal);
    for (const CellCentre& centre : thesisCellCentres()) {
      const auto fix = table.correct(config.tracker.distortion.apply(centre.p));
      ASSERT_TRUE(fix.has_value());
      const double ratio = (fix->p_world - centre.p).squaredNorm() / 2.0 /
                           (fix->systematic_std_m * fix->systematic_std_m);
      (centre.wall ? outer : inner) += ratio;
      ++(centre.wall ? outer_n : inner_n);
    }
  }
  EXPECT_GT(inner / inner_n, 0.5);
  EXPECT_LT(inner / inner_n, 2.0);
  EXPECT_GT(outer / outer_n, 0.5);
  EXPECT_LT(outer / outer_n, 2.0);
}

TEST(TrackerCalibration, SurveyMeansOwnErrorIsPartOfTheResidual) {
  // Undistorted, 4 mm noise, 100 readings per mean: each mean is off by 0.4 mm per axis. At a
  // grid point that is the whole residual; at a cell centre the four means blend with weights
  // 1/4, so their error there has std 0.4 mm * sqrt(4 / 16) = 0.2 mm, on top of the shape.
  TrackerGrid grid = undistortedGrid100();
  const TrackerCalibration table(grid, 0.0);
  EXPECT_NEAR(table.correct({1.5, 2.5})->systematic_std_m, 0.0004, 1e-12);
  EXPECT_NEAR(table.correct({2.0, 3.0})->systematic_std_m, 0.0002, 1e-12);
  const TrackerCalibration shaped(grid, 0.001);  // 1 mm at every cell centre
  EXPECT_NEAR(shaped.correct({2.0, 3.0})->systematic_std_m, std::hypot(0.001, 0.0002), 1e-9);
  grid.readings[3] = 0;
  EXPECT_THROW(TrackerCalibration(grid, 0.0), std::invalid_argument);
}

TEST(TrackerCalibration, ResidualShapeFollowsTheInterpolationError) {
  // Through the default field without noise, the table's error is interpolation error alone.
  // Normalised by the shape's std (scaled by the error's own RMS at the cell centres, as the
  // survey's check points scale it), its mean square over the area must be near 1: about the
  // same size everywhere, not 0 at the nodes and large mid-cell. Uniform is not.
  const TrackerDistortion field;
  const TrackerGrid grid = gridThrough(field, 0.0);
  constexpr TrackerInterpolation kBilinear = TrackerInterpolation::kBilinear;
  const TrackerCalibration unscaled(grid, 1.0, {ResidualShape::kInterpolation, kBilinear});
  double centre2 = 0.0;
  int centres = 0;
  for (const CellCentre& centre : thesisCellCentres()) {
    centre2 += (unscaled.correct(field.apply(centre.p))->p_world - centre.p).squaredNorm() / 2.0;
    ++centres;
  }
  const double residual_std = std::sqrt(centre2 / centres);
  const TrackerCalibration shaped(grid, residual_std, {ResidualShape::kInterpolation, kBilinear});
  const TrackerCalibration uniform(grid, residual_std, {ResidualShape::kUniform, kBilinear});
  double shaped_sum = 0.0;
  double uniform_sum = 0.0;
  int n = 0;
  for (double x = 0.01; x < 5.0; x += 0.0487) {
    for (double y = 0.01; y < 5.0; y += 0.0487) {
      const Eigen::Vector2d p(x, y);
      const auto a = shaped.correct(field.apply(p));
      const auto b = uniform.correct(field.apply(p));
      ASSERT_TRUE(a && b);
      const double e2 = (a->p_world - p).squaredNorm() / 2.0;
      shaped_sum += e2 / (a->systematic_std_m * a->systematic_std_m + 1e-12);
      uniform_sum += e2 / (b->systematic_std_m * b->systematic_std_m);
      ++n;
    }
  }
  // Measured: 1.00 shaped, 0.51 uniform (the uniform std claims twice the variance there is).
  EXPECT_GT(shaped_sum / n, 2.0 / 3.0);
  EXPECT_LT(shaped_sum / n, 1.5);
  EXPECT_LT(uniform_sum / n, 2.0 / 3.0);
}

TEST(TrackerCalibration, ASurveyWithoutCheckPointsClaimsTheThesisResidual) {
  // Nothing measured what the table leaves: it must not claim to be exact.
  SimulatorConfig config;
  const TrackerCalibration table = tableFromSurvey(calibrateSimulatedSurvey(config, false));
  EXPECT_EQ(table.systematicStd(), kThesisTrackerSystematicStd_m);
  EXPECT_EQ(table.options().residual_shape, ResidualShape::kUniform);
  // With check points: the measured std, shaped like interpolation error.
  const TrackerSurveyCalibration checked = calibrateSimulatedSurvey(config);
  EXPECT_EQ(tableFromSurvey(checked).systematicStd(), checked.residual_std_m);
  EXPECT_EQ(tableFromSurvey(checked).options().residual_shape, ResidualShape::kInterpolation);
  EXPECT_EQ(tableFromSurvey(checked, ResidualShape::kUniform).options().residual_shape,
            ResidualShape::kUniform);
}

TEST(TrackerCalibration, ResidualStdLeavesOutTheSurveysOwnNoise) {
  // No distortion, only noise: the table has no systematic error, but each check residual
  // still carries its point's mean noise and the grid means' blended there. residual_std^2 takes
  // their expected share off the mean square; with K check points, 2K axis values, it must be
  // zero to within its own spread, sqrt(2 / 2K) of the mean square (99.9 %: 3.29 of those).
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;
  config.seed = 11;
  const TrackerSurveyCalibration cal = calibrateSimulatedSurvey(config);
  double mean_square = 0.0;
  for (const Eigen::Vector2d& r : cal.check_residuals) {
    mean_square += r.squaredNorm() / 2.0;
  }
  const double axes = 2.0 * static_cast<double>(cal.check_residuals.size());
  mean_square /= static_cast<double>(cal.check_residuals.size());
  EXPECT_LT(cal.residual_std_m * cal.residual_std_m,
            testing::kZ999 * std::sqrt(2.0 / axes) * mean_square)
      << cal.residual_std_m << " vs RMS " << std::sqrt(mean_square);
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
      J * (0.004 * 0.004 * Eigen::Matrix2d::Identity()) * J.transpose();
  EXPECT_TRUE(testing::matricesNear(fix->covariance, expected, 1e-10));
  // The residual is reported apart from the noise (a bias, not averaged away).
  const TrackerCalibration uniform(grid, 0.03, {ResidualShape::kUniform});
  EXPECT_DOUBLE_EQ(uniform.correct(raw)->systematic_std_m, 0.03);
}

TEST(TrackerCalibration, ReadingsOutsideTheSurveyedMeshAreRejected) {
  const TrackerCalibration table(gridThrough(TrackerDistortion{}, 0.003), 0.03);
  EXPECT_FALSE(table.correct({-0.5, 2.5}).has_value());
  EXPECT_FALSE(table.correct({2.5, 5.6}).has_value());
  EXPECT_FALSE(table.correct({std::nan(""), 1.0}).has_value());
}

TEST(TrackerCalibration, RawErrorBoundIsTheLargestCorrectionWithTheNoise) {
  const TrackerDistortion field;
  const TrackerGrid grid = gridThrough(field, 0.003);
  double largest = 0.0;
  for (int j = 0; j < grid.ny(); ++j) {
    for (int i = 0; i < grid.nx(); ++i) {
      const Eigen::Vector2d truth(grid.xs[i], grid.ys[j]);
      largest = std::max(largest, (field.apply(truth) - truth).norm());
    }
  }
  ASSERT_GT(largest, 0.01);  // the default field moves the mesh by centimetres
  const TrackerCalibration table(grid, 0.0);
  EXPECT_NEAR(table.rawErrorBound(), std::sqrt(largest * largest + 0.003 * 0.003), 1e-12);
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

namespace omniloc {

namespace {

/// The default config's survey of lab `seed` with the probe misplaced by `placement_m` per
/// axis.
SimulatorConfig labConfig(std::uint64_t seed, double placement_m) {
  SimulatorConfig config;
  config.seed = seed;
  config.tracker.distortion.sources = randomDistortionSources(seed);
  config.tracker.distortion.sources_from_seed = false;
  config.tracker.survey_placement_std_m = placement_m;
  return config;
}

}  // namespace

TEST(TrackerCalibration, NodeGainIsTheMapsSensitivityToItsGridPoints) {
  // Moving grid point k's mean by e moves the corrected fix by -g_k e (the table believes the
  // field is there); nodeGain2 is sum_k g_k^2. Checked against central differences of the
  // corrected fix over every grid point, on an undistorted mesh (where the inverse map's
  // Jacobian is the identity, so the relation is exact) and through the default field (where
  // it holds to the field's Jacobian, a few per cent).
  const std::vector<double> axis = thesisGridAxis();
  const auto cellOf = [&](double v) {
    int i = 0;
    while (i + 2 < static_cast<int>(axis.size()) && v >= axis[i + 1]) {
      ++i;
    }
    return i;
  };
  const TrackerDistortion field;
  const TrackerDistortion none = [] {
    TrackerDistortion d;
    d.scale_error = 0.0;
    d.rotation_rad = 0.0;
    d.source_scale = 0.0;
    return d;
  }();
  for (const TrackerDistortion* through : {&none, &field}) {
    const TrackerGrid grid = gridThrough(*through, 0.0);
    for (const TrackerInterpolation mode :
         {TrackerInterpolation::kCurvatureCorrected, TrackerInterpolation::kBilinear}) {
      const TrackerCalibration table(grid, 0.0, {ResidualShape::kUniform, mode});
      for (const Eigen::Vector2d& p : {Eigen::Vector2d(2.0, 3.0), Eigen::Vector2d(0.2, 4.8),
                                       Eigen::Vector2d(4.61, 0.37), Eigen::Vector2d(1.5, 2.2)}) {
        const int i = cellOf(p.x());
        const int j = cellOf(p.y());
        const double s = (p.x() - axis[i]) / (axis[i + 1] - axis[i]);
        const double t = (p.y() - axis[j]) / (axis[j + 1] - axis[j]);
        const Eigen::Vector2d raw = through->apply(p);
        constexpr double kStep = 1e-6;
        double sum = 0.0;
        for (std::size_t k = 0; k < grid.measured.size(); ++k) {
          // A placement error along x at grid point k: its mean reads the field there.
          const Eigen::Vector2d at(grid.xs[k % grid.xs.size()], grid.ys[k / grid.xs.size()]);
          TrackerGrid plus = grid;
          TrackerGrid minus = grid;
          plus.measured[k] = through->apply(at + Eigen::Vector2d(kStep, 0.0));
          minus.measured[k] = through->apply(at - Eigen::Vector2d(kStep, 0.0));
          const auto corrected = [&](const TrackerGrid& g) {
            return TrackerCalibration(g, 0.0, {ResidualShape::kUniform, mode})
                .correct(raw)
                ->p_world;
          };
          const Eigen::Vector2d dp = (corrected(plus) - corrected(minus)) / (2.0 * kStep);
          sum += dp.squaredNorm();
        }
        const double tolerance = through == &none ? 1e-5 : 0.05;
        EXPECT_NEAR(sum / table.nodeGain2(i, j, s, t), 1.0, tolerance)
            << p.transpose() << (mode == TrackerInterpolation::kBilinear ? " bilinear" : "");
      }
    }
  }
}

TEST(TrackerCalibration, PlacementErrorAddsToTheSystematicStd) {
  // Undistorted, bilinear: at a grid point the placement error is the whole residual (with
  // the means' own, 0.4 mm from 4 mm over 100 readings); at a cell centre the four corners
  // blend with weights 1/4, sqrt(4 / 16) of it.
  const TrackerGrid grid = undistortedGrid100();
  constexpr double kPlacement = 0.01;
  const TrackerCalibration table(
      grid, 0.0, {ResidualShape::kInterpolation, TrackerInterpolation::kBilinear, kPlacement});
  EXPECT_NEAR(table.correct({1.5, 2.5})->systematic_std_m, std::hypot(0.0004, kPlacement), 1e-12);
  EXPECT_NEAR(table.correct({2.0, 3.0})->systematic_std_m, 0.5 * std::hypot(0.0004, kPlacement),
              1e-12);
  EXPECT_THROW(TrackerCalibration(
                   grid, 0.0, {ResidualShape::kUniform, TrackerInterpolation::kBilinear, -0.01}),
               std::invalid_argument);
}

TEST(TrackerCalibration, SurveyProbeStandsAtTheNominalPointPlusItsPlacementError) {
  // Noise without distortion: each point's mean reading minus the recorded (nominal) point
  // is the probe's placement error plus the mean's noise. Over the 85 points (170 axis
  // values) their mean square must lie in the chi-square band of sigma_p^2 + noise / n.
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;
  config.seed = 5;
  config.tracker.survey_placement_std_m = 0.03;
  const TrackerSurvey survey = simulateTrackerSurvey(config);
  double sum = 0.0;
  double values = 0.0;
  for (const SurveyPoint& point : survey.points) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& r : point.readings) {
      mean += r;
    }
    mean /= static_cast<double>(point.readings.size());
    sum += (mean - point.p_true).squaredNorm();
    values += 2.0;
  }
  EXPECT_EQ(survey.points[8].p_true, Eigen::Vector2d(0.5, 0.5));  // recorded: nominal
  const double n = static_cast<double>(survey.points[0].readings.size());
  const double expected = 0.03 * 0.03 + 0.003 * 0.003 / n;
  EXPECT_GT(sum / values, expected * testing::chiSquareQuantile(values, -testing::kZ999) / values);
  EXPECT_LT(sum / values, expected * testing::chiSquareQuantile(values, testing::kZ999) / values);
  config.noise = NoiseLevel::kNone;  // no errors at all: the probe stands where it should
  for (const SurveyPoint& point : simulateTrackerSurvey(config).points) {
    EXPECT_EQ(point.readings.front(), point.p_true);
  }
}

TEST(TrackerCalibration, PlacementStdComesFromTheMeshsRoughness) {
  // Ten labs surveyed with the probe misplaced by 3 cm per axis. Each lab's roughness
  // estimate is sigma_p^2 chi^2_nu / nu with nu its MeshRoughness::dof (49.5 on the thesis's
  // grid: 56 overlapping third differences, both axes), so their mean over the labs is a
  // chi-square mean with the summed dof: its 99.9 % band. The field's own roughness adds to
  // it; measured on the same labs placed exactly (1.0 mm RMS, 0.1 % of the variance) and
  // added to the band's top. The calibration's placement_std pools the roughness with the
  // check points where the two agree, so it is at least as sure: the same band holds it.
  constexpr double kPlacement = 0.03;
  double rough = 0.0;
  double field_rough = 0.0;
  double calibrated = 0.0;
  double dof = 0.0;
  constexpr int kLabs = 10;
  for (std::uint64_t seed = 1; seed <= kLabs; ++seed) {
    const TrackerSurveyCalibration cal = calibrateSimulatedSurvey(labConfig(seed, kPlacement));
    const MeshRoughness r = meshRoughness(cal.grid);
    ASSERT_TRUE(r.measured);
    rough += r.variance / kLabs;
    dof += r.dof;
    calibrated += cal.placement_std_m * cal.placement_std_m / kLabs;
    const TrackerSurveyCalibration exact = calibrateSimulatedSurvey(labConfig(seed, 0.0));
    field_rough += meshRoughness(exact.grid).variance / kLabs;
    // Placed exactly, the field's roughness (0.6 to 1.3 mm on these labs) is far more than the
    // check points allow placement to be: the calibration finds none, and the residual is the
    // interpolation error's alone, as before placement was modelled.
    EXPECT_LT(std::sqrt(std::max(0.0, meshRoughness(exact.grid).variance)), 0.002);
    EXPECT_EQ(exact.placement_std_m, 0.0) << seed;
    EXPECT_LT(exact.residual_std_m, 0.0005) << seed;
  }
  const double variance = kPlacement * kPlacement;
  const double lo = variance * testing::chiSquareQuantile(dof, -testing::kZ999) / dof;
  const double hi = variance * testing::chiSquareQuantile(dof, testing::kZ999) / dof + field_rough;
  EXPECT_GT(rough, lo) << std::sqrt(rough);
  EXPECT_LT(rough, hi) << std::sqrt(rough);
  EXPECT_GT(calibrated, lo) << std::sqrt(calibrated);
  EXPECT_LT(calibrated, hi) << std::sqrt(calibrated);
}

TEST(TrackerCalibration, MisplacedSurveysTableClaimsTheErrorItHas) {
  // Labs surveyed with the probe misplaced by 3 cm: the table's error over the area (read
  // through the field without noise, so the error is the table's alone), normalised by the
  // systematic std it claims there, must have a mean square near 1. Each lab's mean square is
  // a quadratic form in its 98 placement errors (49 points, two axes; the lattice's errors
  // are blends of them), so it has at most 98 degrees of freedom, fewer as the blend weights
  // are uneven, and it also carries the lab's error in its estimated placement std. The band
  // is therefore taken from the labs' own spread: the mean over independent labs within
  // 3.29 of its standard error. (The estimated std comes from the same errors, which partly
  // normalises each lab: measured 0.97 with a spread of 0.12 per lab, below the fixed-std
  // bound sqrt(2 / 98) = 0.14.)
  constexpr int kLabs = 12;
  std::vector<double> per_lab;
  for (std::uint64_t seed = 101; seed < 101 + kLabs; ++seed) {
    const SimulatorConfig config = labConfig(seed, 0.03);
    const TrackerCalibration table = tableFromSurvey(calibrateSimulatedSurvey(config));
    double sum = 0.0;
    int n = 0;
    for (double x = 0.05; x < 5.0; x += 0.1) {
      for (double y = 0.05; y < 5.0; y += 0.1) {
        const Eigen::Vector2d p(x, y);
        const auto fix = table.correct(config.tracker.distortion.apply(p));
        if (!fix) {
          continue;  // a misplaced edge point can pull the mesh inside the area
        }
        sum += (fix->p_world - p).squaredNorm() / 2.0 /
               (fix->systematic_std_m * fix->systematic_std_m);
        ++n;
      }
    }
    ASSERT_GT(n, 2000);
    per_lab.push_back(sum / n);
  }
  double mean = 0.0;
  for (double q : per_lab) {
    mean += q / kLabs;
  }
  double spread = 0.0;
  for (double q : per_lab) {
    spread += (q - mean) * (q - mean) / (kLabs - 1);
  }
  const double standard_error = std::sqrt(spread / kLabs);
  EXPECT_NEAR(mean, 1.0, testing::kZ999 * standard_error)
      << "spread " << std::sqrt(spread) << " per lab";
}

}  // namespace omniloc
