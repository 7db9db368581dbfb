#include "omniloc/odometry/twist_odometry_model.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace omniloc {

TEST(TwistOdometry, IncrementIsTheScaledTwistTimesTheInterval) {
  TwistParameters p;
  p.scale_linear = 0.9;
  p.scale_angular = 0.8;
  const OdometryIncrement inc = twistIncrement(p, TwistSample{0.0, 0.5, 0.1, -0.25}, 0.2);
  EXPECT_NEAR(inc.increment.dx_m, 0.09, 1e-15);
  EXPECT_NEAR(inc.increment.dy_m, 0.018, 1e-15);
  EXPECT_NEAR(inc.increment.dpsi_rad, -0.04, 1e-15);
  // Per unit relative error of the angular scale, with the filter's sign.
  EXPECT_TRUE(inc.drift_jacobian_s.isApprox(Eigen::Vector3d(0.0, 0.0, 0.04)));
}

TEST(TwistOdometry, VarianceGrowsWithDistanceAndAngleNotTime) {
  TwistParameters p;
  p.noise = {1e-3, 2e-4, 5e-3, 1e-3};
  const OdometryIncrement standing = twistIncrement(p, TwistSample{0.0, 0.0, 0.0, 0.0}, 10.0);
  EXPECT_TRUE(standing.covariance.isZero());
  const OdometryIncrement driven = twistIncrement(p, TwistSample{0.0, 0.3, 0.4, 0.5}, 2.0);
  // ds = 1 m, dpsi = 1 rad.
  EXPECT_NEAR(driven.covariance(0, 0), 1e-3, 1e-15);
  EXPECT_NEAR(driven.covariance(1, 1), 2e-4, 1e-15);
  EXPECT_NEAR(driven.covariance(2, 2), 5e-3 + 1e-3, 1e-15);
  EXPECT_EQ(driven.covariance(0, 1), 0.0);
  // Twice the interval at half the speed: the same covariance (distance, not time).
  const OdometryIncrement slow = twistIncrement(p, TwistSample{0.0, 0.15, 0.2, 0.25}, 4.0);
  EXPECT_NEAR((slow.covariance - driven.covariance).cwiseAbs().maxCoeff(), 0.0, 1e-15);
}

TEST(TwistOdometry, ValidationRejectsNonsense) {
  TwistParameters p;
  p.scale_angular = 0.0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = TwistParameters{};
  p.noise.variance_long_m2_per_m = -1.0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = TwistParameters{};
  p.latency_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(p), std::invalid_argument);
  EXPECT_NO_THROW(validate(TwistParameters{}));
}

TEST(TwistOdometry, LatencyUncertaintyCostsTheChangeTimesItsStd) {
  TwistParameters p;
  p.scale_angular = 0.5;
  p.latency_std_s = 0.1;
  OdometryIncrement inc = twistIncrement(p, TwistSample{0.0, 0.0, 0.0, 0.0}, 1.0);
  addLatencyUncertainty(p, TwistSample{0.0, 0.2, 0.0, 0.4}, TwistSample{1.0, 0.5, 0.0, -0.4}, inc);
  // (0.1 * 0.3)^2, 0, (0.1 * 0.5 * 0.8)^2.
  EXPECT_NEAR(inc.covariance(0, 0), 9e-4, 1e-15);
  EXPECT_EQ(inc.covariance(1, 1), 0.0);
  EXPECT_NEAR(inc.covariance(2, 2), 1.6e-3, 1e-15);
  p.latency_std_s = 0.0;  // exact latency: nothing added
  OdometryIncrement exact = twistIncrement(p, TwistSample{0.0, 0.0, 0.0, 0.0}, 1.0);
  addLatencyUncertainty(p, TwistSample{0.0, 0.2, 0.0, 0.4}, TwistSample{1.0, 0.5, 0.0, -0.4},
                        exact);
  EXPECT_TRUE(exact.covariance.isZero());
}

}  // namespace omniloc
