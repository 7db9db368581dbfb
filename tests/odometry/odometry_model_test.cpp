#include "omniloc/odometry/odometry_model.hpp"

#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "omniloc/odometry/pose_propagation.hpp"
#include "support/numerical_jacobian.hpp"
#include "support/odometry_fixtures.hpp"

namespace omniloc {

namespace {

class IncrementJacobian : public ::testing::TestWithParam<KinematicsMethod> {};

}  // namespace

/// gtest prints a parameter in test listings; without this it dumps the enum's bytes.
void PrintTo(KinematicsMethod method, std::ostream* os) {
  *os << toString(method);
}

TEST_P(IncrementJacobian, MatchesCentralDifferencesInRolledDistance) {
  const Platform platform = thesisPlatform();
  const OdometryModel model(platform, GetParam(), {});
  auto pair = testing::samplesForIncrement(platform, {0.006, -0.002, 0.01}, 3.0);
  pair.current.steer_rad[0] += 0.05;  // one module steering during the sample
  pair.current.steer_rad[3] -= 0.02;
  WheelDisplacements wheels;
  computeWheelDisplacements(platform, pair.previous, pair.current, wheels);
  const auto J = model.incrementJacobian(wheels);

  const auto f = [&](const Eigen::Vector4d& extra_rolled_m) {
    OdometrySample shifted = pair.current;
    for (int i = 0; i < 4; ++i) {
      shifted.drive_rad[i] += extra_rolled_m(i) / platform.modules[i].wheel_radius_m;
    }
    return Eigen::Vector3d(model.increment(pair.previous, shifted).increment.vector());
  };
  const Eigen::Matrix<double, 3, 4> J_numerical =
      testing::numericalJacobian<3, 4>(f, Eigen::Vector4d::Zero());
  EXPECT_TRUE(
      testing::matricesNear(Eigen::Matrix<double, 3, 4>(J.leftCols<4>()), J_numerical, 1e-9));
}

INSTANTIATE_TEST_SUITE_P(BothSolutions, IncrementJacobian,
                         ::testing::Values(KinematicsMethod::kLeastSquares,
                                           KinematicsMethod::kAveraging),
                         [](const ::testing::TestParamInfo<KinematicsMethod>& param_info) {
                           return std::string(toString(param_info.param));
                         });

TEST(OdometryModel, AveragingCovarianceOfAStraightStepIsEquation312) {
  // One straight step of ds on the rectangle: var(dPx) = Vo ds / 4, var(dpsi) = Vo ds /(16 w^2)
  // (3.12 per step), dPy exactly known (all modules point forward).
  const Platform platform = thesisPlatform();
  const double Vo = 1.4e-4;
  const double ds = 0.01;
  const double w = 0.20;
  const OdometryModel model(platform, KinematicsMethod::kAveraging, {Vo});
  const auto pair = testing::samplesForIncrement(platform, {ds, 0.0, 0.0});
  const Eigen::Matrix3d C = model.increment(pair.previous, pair.current).covariance;
  EXPECT_NEAR(C(0, 0), Vo * ds / 4.0, 1e-18);
  EXPECT_NEAR(C(2, 2), Vo * ds / (16.0 * w * w), 1e-18);
  EXPECT_NEAR(C(1, 1), 0.0, 1e-20);
  EXPECT_NEAR(C(0, 2), 0.0, 1e-20);
}

TEST(OdometryModel, PropagatedStraightLineMatchesClosedForm) {
  // Many small straight steps: the lateral variance tends to Vo s^3 / (48 w^2) (3.12).
  const Platform platform = thesisPlatform();
  const double Vo = 1.4e-4;
  const double w = 0.20;
  const OdometryModel model(platform, KinematicsMethod::kAveraging, {Vo});
  const int steps = 4000;
  const double s = 4.0;
  const auto pair = testing::samplesForIncrement(platform, {s / steps, 0.0, 0.0});
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  Pose2 pose;
  for (int k = 0; k < steps; ++k) {
    const OdometryIncrement step = model.increment(pair.previous, pair.current);
    Eigen::Matrix3d Jx;
    Eigen::Matrix3d Ju;
    pose = propagatePose(pose, step.increment, &Jx, &Ju);
    P = propagateCovariance(P, Jx, Ju, step.covariance);
  }
  EXPECT_NEAR(pose.x(), s, 1e-12);
  EXPECT_NEAR(P(0, 0), Vo * s / 4.0, 1e-12);
  EXPECT_NEAR(P(2, 2), Vo * s / (16.0 * w * w), 1e-12);
  EXPECT_NEAR(P(1, 1) / (Vo * s * s * s / (48.0 * w * w)), 1.0, 1e-6);
}

TEST(OdometryModel, LeastSquaresCovarianceIsProjectedThroughThePseudoInverse) {
  const Platform platform = thesisPlatform();
  const double Vo = 1e-4;
  const OdometryModel model(platform, KinematicsMethod::kLeastSquares, {Vo});
  const auto pair = testing::samplesForIncrement(platform, {0.01, 0.0, 0.0});
  const Eigen::Matrix3d C = model.increment(pair.previous, pair.current).covariance;
  // dpsi = w (ds1 - ds2 - ds3 + ds4) / (4 (l^2 + w^2)) on a straight: var = Vo ds
  // w^2/(4(l^2+w^2)^2)
  const double l = 0.25;
  const double w = 0.20;
  const double q = l * l + w * w;
  EXPECT_NEAR(C(2, 2), Vo * 0.01 * w * w / (4.0 * q * q), 1e-18);
}

TEST(OdometryModel, AWheelThatDidNotTickIsNotClaimedExact) {
  // Only WM1 ticked: the others may have rolled up to one count each, unseen.
  const Platform platform = thesisPlatform();
  const double Vo = 1.4e-4;
  const OdometryModel model(platform, KinematicsMethod::kAveraging, {Vo});
  auto pair = testing::samplesForIncrement(platform, {0.0, 0.0, 0.0});
  const double count_rad = platform.modules[0].driveQuantumRad();
  pair.current.drive_rad[0] += count_rad;
  const Eigen::Matrix3d C = model.increment(pair.previous, pair.current).covariance;
  // Averaging on a straight: var(dPx) = sum_i var(ds_i) / 16, every wheel at one count.
  const double count_m = count_rad * platform.modules[0].wheel_radius_m;
  EXPECT_NEAR(C(0, 0), 4.0 * Vo * count_m / 16.0, 1e-20);
  // dpsi = (ds1 - ds2 - ds3 + ds4) / (8 w) on a straight, w = 0.2 m.
  EXPECT_NEAR(C(2, 2), 4.0 * Vo * count_m / (64.0 * 0.04), 1e-20);
}

TEST(OdometryModel, StandingWheelsGiveAnExactZeroIncrement) {
  const Platform platform = thesisPlatform();
  const OdometryModel model(platform, KinematicsMethod::kLeastSquares, {1.4e-4});
  auto pair = testing::samplesForIncrement(platform, {0.0, 0.0, 0.0});
  pair.current.steer_rad[2] += 0.1;  // steering alone moves no contact point
  const OdometryIncrement step = model.increment(pair.previous, pair.current);
  EXPECT_EQ(step.covariance, Eigen::Matrix3d::Zero());
  EXPECT_EQ(step.increment.vector(), Eigen::Vector3d::Zero());
}

TEST(OdometryModel, RejectsNegativeVarianceBasis) {
  EXPECT_THROW(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {-1.0}),
               std::invalid_argument);
}

}  // namespace omniloc
