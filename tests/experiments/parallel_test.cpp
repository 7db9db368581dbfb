// The Monte Carlo runs on several threads give the results of one thread, bit for bit.

#include "omniloc/experiments/parallel.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "omniloc/experiments/chapter_3.hpp"
#include "omniloc/experiments/chapter_5.hpp"
#include "omniloc/experiments/chapter_6.hpp"
#include "omniloc/experiments/table_2_1.hpp"

namespace omniloc {
namespace {

ParallelOptions jobs(int n) {
  ParallelOptions p;
  p.jobs = n;
  return p;
}

TEST(ParallelMap, KeepsIndexOrderAndCountsProgress) {
  int calls = 0;
  int last_done = 0;
  ParallelOptions p = jobs(3);
  p.on_done = [&](int done, int total) {
    ++calls;
    last_done = done;
    EXPECT_EQ(total, 50);
  };
  const std::vector<int> squares = parallelMap(
      50, [](int k) { return k * k; }, p);
  ASSERT_EQ(squares.size(), 50u);
  for (int k = 0; k < 50; ++k) {
    EXPECT_EQ(squares[static_cast<std::size_t>(k)], k * k);
  }
  EXPECT_EQ(calls, 50);
  EXPECT_EQ(last_done, 50);
}

TEST(ParallelMap, RethrowsARunsException) {
  EXPECT_THROW(parallelMap(
                   8,
                   [](int k) {
                     if (k == 5) {
                       throw std::runtime_error("run 5");
                     }
                     return k;
                   },
                   jobs(2)),
               std::runtime_error);
}

TEST(ParallelExperiments, Table21IsIdenticalOnOneAndTwoThreads) {
  Table21Options options;
  options.runs = 2;
  const std::vector<Table21Row> one = runTable21(options);
  options.parallel = jobs(2);
  const std::vector<Table21Row> two = runTable21(options);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].mean_e_long_m, two[k].mean_e_long_m) << k;  // exactly: the same sums
    EXPECT_EQ(one[k].mean_e_lat_m, two[k].mean_e_lat_m) << k;
    EXPECT_EQ(one[k].mean_e_psi_rad, two[k].mean_e_psi_rad) << k;
    EXPECT_EQ(one[k].mean_abs_e_long_m, two[k].mean_abs_e_long_m) << k;
  }
}

TEST(ParallelExperiments, Chapter3IsIdenticalOnOneAndTwoThreads) {
  const Chapter3Results one = runChapter3(2);
  const Chapter3Results two = runChapter3(2, jobs(2));
  EXPECT_EQ(one.odometry.Vo, two.odometry.Vo);
  EXPECT_EQ(one.odometry.Vo_correlated, two.odometry.Vo_correlated);
  ASSERT_EQ(one.odometry.series.size(), two.odometry.series.size());
  for (std::size_t k = 0; k < one.odometry.series.size(); ++k) {
    EXPECT_EQ(one.odometry.series[k].measured_m2, two.odometry.series[k].measured_m2) << k;
  }
  EXPECT_EQ(one.gyro.scale, two.gyro.scale);
  EXPECT_EQ(one.gyro.rate_variance_rad2_per_rad, two.gyro.rate_variance_rad2_per_rad);
}

TEST(ParallelExperiments, Chapter6IsIdenticalOnOneAndTwoThreads) {
  const std::vector<FusionRow> one = runChapter6Tables(2);
  const std::vector<FusionRow> two = runChapter6Tables(2, jobs(2));
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].mean_rmse_position_m, two[k].mean_rmse_position_m) << k;
    EXPECT_EQ(one[k].mean_nees, two[k].mean_nees) << k;
    EXPECT_EQ(one[k].mean_nees_final, two[k].mean_nees_final) << k;
    EXPECT_EQ(one[k].mean_abs_e_psi_rad, two[k].mean_abs_e_psi_rad) << k;
  }
  const std::vector<TrackerRatePoint> fig_one = runFigure61(2);
  const std::vector<TrackerRatePoint> fig_two = runFigure61(2, jobs(2));
  ASSERT_EQ(fig_one.size(), fig_two.size());
  for (std::size_t k = 0; k < fig_one.size(); ++k) {
    EXPECT_EQ(fig_one[k].mean_rmse_position_m, fig_two[k].mean_rmse_position_m) << k;
    EXPECT_EQ(fig_one[k].mean_end_position_m, fig_two[k].mean_end_position_m) << k;
  }
}

TEST(ParallelExperiments, StereoDemoTableIsIdenticalOnOneAndTwoThreads) {
  const StereoDemoTable one = runStereoDemoTable(2);
  const StereoDemoTable two = runStereoDemoTable(2, jobs(2));
  ASSERT_EQ(one.rows.size(), two.rows.size());
  for (std::size_t k = 0; k < one.rows.size(); ++k) {
    EXPECT_EQ(one.rows[k].end_position_m, two.rows[k].end_position_m) << k;
    EXPECT_EQ(one.rows[k].nees_mean, two.rows[k].nees_mean) << k;
    EXPECT_EQ(one.rows[k].median_ratio_to_odometry, two.rows[k].median_ratio_to_odometry) << k;
  }
}

}  // namespace
}  // namespace omniloc
