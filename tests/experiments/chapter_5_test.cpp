// The stereo experiments of the report (docs/stereo-experiments.md): each test runs the
// experiment as `omniloc report` does and checks the claim the report makes from it.

#include "omniloc/experiments/chapter_5.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "support/statistics.hpp"

namespace omniloc {

namespace {

const TriangulationCase& caseAt(const Figure510& figure, double range_m, double bearing_rad) {
  for (const TriangulationCase& c : figure.cases) {
    if (std::abs(c.range_m - range_m) < 1e-9 && std::abs(c.bearing_rad - bearing_rad) < 1e-9) {
      return c;
    }
  }
  throw std::logic_error("no such case");
}

}  // namespace

TEST(Figure510, TwoSigmaEllipseCoversItsShareOfTheCloudAt2m) {
  const Figure510 figure = runFigure510();
  ASSERT_EQ(figure.cases.size(), 15u);
  for (const TriangulationCase& c : figure.cases) {
    std::printf(
        "[ fig 5.10 ] %.0f m %+4.0f deg: coverage %.4f, mean offset along the ray %+.4f m"
        " (predicted %+.4f), median %+.4f, across %+.4f, not triangulated %d\n",
        c.range_m, radToDeg(c.bearing_rad), c.coverage, c.mean_offset_along_ray_m,
        c.predicted_bias_along_ray_m, c.median_offset_along_ray_m, c.mean_offset_across_ray_m,
        c.not_triangulated);
  }
  // Each draw is inside or not: the count is binomial, with p = 1 - e^-2 if (5.4) holds.
  const double p = figure.expected_coverage;
  for (const double bearing : {-degToRad(30.0), 0.0, degToRad(30.0)}) {
    const TriangulationCase& c = caseAt(figure, 2.0, bearing);
    const double band = testing::kZ999 * std::sqrt(p * (1.0 - p) / c.draws);
    EXPECT_NEAR(c.coverage, p, band) << "bearing " << radToDeg(bearing) << " deg";
  }
}

TEST(Figure510, TheCloudsMeanLiesBeyondTheTruthAt5m) {
  const TriangulationCase c = caseAt(runFigure510(), 5.0, 0.0);
  // The depth 2bf/d is convex in the disparity: its mean is biased far, by about
  // r (s^2 + 3 s^4) = 0.27 m here (s = 0.22), while its median is not. The spread of the mean
  // over 4000 draws is about r s / sqrt(4000) = 0.017 m (more with the far tail), so an
  // unbiased cloud would not reach 0.1 m, and a median off by 0.05 m would be 2 of its spreads.
  EXPECT_GT(c.mean_offset_along_ray_m, 0.1);
  EXPECT_NEAR(c.mean_offset_along_ray_m, c.predicted_bias_along_ray_m, 0.1);
  EXPECT_NEAR(c.median_offset_along_ray_m, 0.0, 0.05);
}

TEST(Figure62, LandmarkInitialisationCorrectsAWrongStart) {
  const Figure62 figure = runFigure62();
  std::printf(
      "[ fig 6.2 ] end %.4f m corrected, %.4f m kept; largest after the first frame "
      "%.4f / %.4f m; %d readings\n",
      figure.corrected.end_position_error_m, figure.uncorrected.end_position_error_m,
      figure.corrected_max_error_after_m, figure.uncorrected_max_error_after_m,
      figure.initialisation_readings);
  EXPECT_LE(figure.corrected.end_position_error_m, 0.03);
  // The contrast the figure shows: kept, the wrong pose is never put right.
  EXPECT_GE(figure.uncorrected_max_error_after_m, 0.3);
  EXPECT_GT(figure.initialisation_readings, 0);
}

TEST(StereoDemoTable, StereoCutsTheEndErrorOfOdometryAloneFivefold) {
  const StereoDemoTable table = runStereoDemoTable(3);
  ASSERT_EQ(table.rows.size(), 4u);
  for (const StereoDemoRow& row : table.rows) {
    std::printf("[ demo ] %-18s mean end %.4f m, median %.4f m, ratio %.3f, NEES %.2f (%d out)\n",
                row.sensors.c_str(), row.mean_end_position_m, row.median_end_position_m,
                row.median_ratio_to_odometry, row.mean_nees, row.nees_out_of_band);
  }
  EXPECT_EQ(table.rows[0].sensors, "odometry");
  EXPECT_LE(table.rows[2].median_ratio_to_odometry, 0.2) << table.rows[2].sensors;
  EXPECT_LE(table.rows[3].median_ratio_to_odometry, 0.2) << table.rows[3].sensors;
}

TEST(Table63, StagesArePositiveAndAddUpToTheWhole) {
  Table63Options options;
  options.rendered_pairs = 3;  // rendering dominates the test's time
  const Table63 table = runTable63(options);
  std::printf(
      "[ table 6.3 ] image %.3f ms, triangulation %.4f ms, odometry+gyro %.3f ms, "
      "augmented %.3f ms, sum %.3f ms, whole %.3f ms (estimator %.3f ms)\n",
      table.image_processing_s * 1e3, table.triangulation_s * 1e3, table.odometry_gyro_s * 1e3,
      table.augmented_updates_s * 1e3, table.stagesSum() * 1e3, table.whole_s * 1e3,
      table.estimator_whole_s * 1e3);
  EXPECT_GT(table.image_processing_s, 0.0);
  EXPECT_GT(table.triangulation_s, 0.0);
  EXPECT_GT(table.odometry_gyro_s, 0.0);
  EXPECT_GT(table.augmented_updates_s, 0.0);
  EXPECT_NEAR(table.stagesSum() / table.whole_s, 1.0, 0.1);
  // The estimator's part alone, where the clocks around its pieces could miss something.
  const double estimator_stages =
      table.triangulation_s + table.odometry_gyro_s + table.augmented_updates_s;
  EXPECT_NEAR(estimator_stages / table.estimator_whole_s, 1.0, 0.1);
  EXPECT_EQ(table.frames, 120);  // 2 Hz for 60 s
  EXPECT_LE(table.end_position_error_m, 0.05) << "the timed replay estimated the run";
}

}  // namespace omniloc
