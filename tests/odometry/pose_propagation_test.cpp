#include "omniloc/odometry/pose_propagation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <ostream>
#include <string>

#include "support/numerical_jacobian.hpp"

namespace omniloc {

namespace {

Eigen::Vector3d stateDifference(const Pose2& a, const Pose2& b) {
  return {a.x() - b.x(), a.y() - b.y(), angleDifference(a.heading(), b.heading())};
}

struct Case {
  const char* name;  ///< the test's name suffix
  Pose2 pose;
  Increment2 increment;
};

/// gtest prints a parameter in test listings; without this it dumps the struct's bytes.
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

class PosePropagationJacobians : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(PosePropagationJacobians, MatchCentralDifferences) {
  const Case c = GetParam();
  Eigen::Matrix3d J_pose;
  Eigen::Matrix3d J_inc;
  const Pose2 nominal = propagatePose(c.pose, c.increment, &J_pose, &J_inc);

  const auto f_pose = [&](const Eigen::Vector3d& x) {
    return stateDifference(propagatePose(Pose2(x.x(), x.y(), x.z()), c.increment), nominal);
  };
  const auto f_inc = [&](const Eigen::Vector3d& u) {
    return stateDifference(propagatePose(c.pose, Increment2::fromVector(u)), nominal);
  };
  EXPECT_TRUE(testing::matricesNear(
      J_pose, testing::numericalJacobian<3, 3>(f_pose, c.pose.vector()), 1e-8));
  EXPECT_TRUE(testing::matricesNear(
      J_inc, testing::numericalJacobian<3, 3>(f_inc, c.increment.vector()), 1e-8));
}

INSTANTIATE_TEST_SUITE_P(
    HardCases, PosePropagationJacobians,
    ::testing::Values(Case{"general", Pose2(1.0, 2.0, 0.3), Increment2{0.01, 0.002, 0.004}},
                      Case{"straight", Pose2(0.0, 0.0, 0.0), Increment2{0.01, 0.0, 0.0}},
                      Case{"through_pi", Pose2(-1.0, 0.5, 3.1), Increment2{0.02, -0.01, 0.08}},
                      Case{"rotation", Pose2(0.2, 0.1, -2.0), Increment2{0.0, 0.0, 0.5}},
                      Case{"tiny_turn", Pose2(0.0, 0.0, 1.0), Increment2{0.3, 0.1, 1e-9}},
                      Case{"large_turn", Pose2(0.0, 0.0, 1.0), Increment2{0.5, -0.2, 2.5}}),
    [](const ::testing::TestParamInfo<Case>& param_info) {
      return std::string(param_info.param.name);
    });

TEST(PosePropagation, IntegratesACircleExactly) {
  // 100 equal constant-curvature steps round a 1 m circle end at the start (eqs. 2.8-2.9 are
  // exact for constant curvature).
  Pose2 pose;
  const double step = 2.0 * kPi / 100.0;
  for (int k = 0; k < 100; ++k) {
    pose = propagatePose(pose, {step, 0.0, step});
  }
  EXPECT_NEAR(pose.x(), 0.0, 1e-12);
  EXPECT_NEAR(pose.y(), 0.0, 1e-12);
  EXPECT_NEAR(angleDifference(pose.heading(), 0.0), 0.0, 1e-12);
}

TEST(PosePropagation, CovarianceStaysSymmetricPositiveSemiDefinite) {
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d C = Eigen::Vector3d(1e-6, 0.0, 4e-6).asDiagonal();
  Pose2 pose;
  for (int k = 0; k < 5000; ++k) {
    Eigen::Matrix3d Jx;
    Eigen::Matrix3d Ju;
    pose = propagatePose(pose, {0.002, 0.0, 0.001}, &Jx, &Ju);
    P = propagateCovariance(P, Jx, Ju, C);
  }
  EXPECT_EQ(P, P.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(P);
  EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-15);
}

TEST(PosePropagation, RankTwoCovarianceUpdateEqualsTheFullProduct) {
  Eigen::Matrix3d P;
  P << 4e-4, 1e-5, -2e-5, 1e-5, 9e-4, 3e-5, -2e-5, 3e-5, 2.5e-3;
  Eigen::Matrix3d C;
  C << 1e-6, 2e-8, 1e-7, 2e-8, 3e-7, -4e-8, 1e-7, -4e-8, 5e-6;
  Eigen::Matrix3d Jx;
  Eigen::Matrix3d Ju;
  propagatePose(Pose2(1.0, -2.0, 2.5), {0.3, -0.1, 0.4}, &Jx, &Ju);
  const Eigen::Matrix3d full = Jx * P * Jx.transpose() + Ju * C * Ju.transpose();
  EXPECT_TRUE(propagateCovariance(P, Jx, Ju, C).isApprox(full, 1e-14));
}

TEST(PosePropagation, ComposedHeadingCosineDoesNotDriftFromTheAngle) {
  // The new heading's cos/sin are composed from the old ones (no library call); a million
  // steps (2.2 h at 125 Hz) must leave them on the angle's to within 1e-12.
  Pose2 pose(0.0, 0.0, 0.3);
  for (int k = 0; k < 1000000; ++k) {
    pose = propagatePose(pose, {0.002, 0.0001, 0.0123 * std::sin(1e-4 * k)});
  }
  EXPECT_NEAR(pose.rotation().cos(), std::cos(pose.heading()), 1e-12);
  EXPECT_NEAR(pose.rotation().sin(), std::sin(pose.heading()), 1e-12);
}

}  // namespace omniloc
