#include <gtest/gtest.h>

#include "omniloc/filters/dead_reckoning_filter.hpp"
#include "omniloc/sensors/gyro_integrator.hpp"

namespace omniloc {

TEST(GyroIntegrator, InterpolatesTheIntegratedRateAndForgetsOldReadings) {
  GyroIntegrator g;
  for (int k = 0; k <= 2000; ++k) {
    g.add({0.008 * k, 0.5});
  }
  EXPECT_NEAR(*g.angleAt(15.004) - *g.angleAt(14.0), 0.5 * 1.004, 1e-12);
  EXPECT_FALSE(g.angleAt(0.1).has_value());  // dropped from the ring
  EXPECT_FALSE(g.angleAt(16.1).has_value());  // not yet measured
  EXPECT_DOUBLE_EQ(g.firstTime(), 0.0);
}

TEST(GyroModel, CorrectionAndVarianceFollowTheThesis) {
  GyroParameters p;
  // (3.15): raw = Kg dpsi + drift dt.
  const double dpsi = 0.01;
  const double raw = p.scale * dpsi + 1e-4 * 0.008;
  EXPECT_NEAR(correctedGyroIncrement(p, raw, 1e-4, 0.008), dpsi, 1e-15);
  // (3.16) scaled by the correction factor squared.
  EXPECT_NEAR(gyroIncrementVariance(p, 0.008, -dpsi),
              (9.475e-7 * 0.008 + 5e-4 * dpsi) / (p.scale * p.scale), 1e-18);
}

TEST(DeadReckoningFilter, GyroPullsTheHeadingIncrementByTheVarianceRatio) {
  OdometryIncrement odo;
  odo.increment = {0.01, 0.0, 0.002};
  odo.covariance = Eigen::Vector3d(1e-6, 1e-6, 3e-6).asDiagonal();
  EkfUpdate<3, 1> report;
  const OdometryIncrement fused = fuseGyroIncrement(odo, 0.003, 1e-6, &report);
  EXPECT_NEAR(fused.increment.dpsi_rad, 0.002 + 0.75 * 0.001, 1e-15);
  EXPECT_NEAR(fused.covariance(2, 2), 0.75e-6, 1e-18);
  EXPECT_DOUBLE_EQ(fused.increment.dx_m, 0.01);  // uncorrelated: untouched
  EXPECT_NEAR(report.nis, 1e-6 / 4e-6, 1e-12);
}

}  // namespace omniloc
