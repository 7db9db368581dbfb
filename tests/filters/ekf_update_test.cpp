#include "omniloc/filters/ekf_update.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "omniloc/filters/chi_square.hpp"

namespace omniloc {

TEST(ChiSquare, QuantilesMatchTables) {
  EXPECT_NEAR(chiSquareQuantile(1, 0.999), 10.828, 1e-3);
  EXPECT_NEAR(chiSquareQuantile(2, 0.999), 13.816, 1e-3);
  EXPECT_NEAR(chiSquareQuantile(3, 0.95), 7.815, 0.01 * 7.815);  // Wilson-Hilferty: < 1 %
  EXPECT_NEAR(chiSquareQuantile(300, 0.975), 349.874, 0.01);
  EXPECT_NEAR(normalQuantile(0.975), 1.959964, 1e-6);
  EXPECT_THROW(chiSquareQuantile(0, 0.5), std::invalid_argument);
}

TEST(EkfUpdate, ScalarCaseIsTheTextbookKalmanGain) {
  Eigen::Matrix<double, 1, 1> P(4.0);
  const auto u =
      ekfUpdate<1, 1>(P, Eigen::Matrix<double, 1, 1>(2.0), Eigen::Matrix<double, 1, 1>(1.0),
                      Eigen::Matrix<double, 1, 1>(1.0));
  ASSERT_TRUE(u.accepted);
  EXPECT_NEAR(u.correction(0), 0.8 * 2.0, 1e-15);  // K = 4 / (4 + 1)
  EXPECT_NEAR(P(0, 0), 0.8, 1e-15);                // (1 - K) P
  EXPECT_NEAR(u.nis, 4.0 / 5.0, 1e-15);
}

TEST(EkfUpdate, GateRejectsLargeInnovationAndLeavesCovariance) {
  Eigen::Matrix2d P = Eigen::Matrix2d::Identity() * 1e-4;
  const Eigen::Matrix2d before = P;
  const auto u = ekfUpdate<2, 2>(P, Eigen::Vector2d(1.0, 0.0), Eigen::Matrix2d::Identity(),
                                 Eigen::Matrix2d::Identity() * 1e-4, chiSquareQuantile(2, 0.999));
  EXPECT_FALSE(u.accepted);
  EXPECT_FALSE(u.degenerate);
  EXPECT_GT(u.nis, 1000.0);
  EXPECT_EQ(P, before);
}

TEST(EkfUpdate, JosephFormStaysSymmetricPositiveSemiDefinite) {
  // A nearly perfect measurement of a badly conditioned prior: the simple (I - K H) P form
  // loses positive definiteness here; Joseph's does not.
  Eigen::Matrix3d P;
  P << 1e4, 9.999e3, 0.0, 9.999e3, 1e4, 0.0, 0.0, 0.0, 1e-8;
  Eigen::Matrix<double, 2, 3> H;
  H << 1, 0, 0, 0, 1, 0;
  for (int k = 0; k < 100; ++k) {
    ekfUpdate<3, 2>(P, Eigen::Vector2d(0.0, 0.0), H, Eigen::Matrix2d::Identity() * 1e-12);
  }
  EXPECT_EQ(P, P.transpose());
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P).eigenvalues().minCoeff(), -1e-18);
}

TEST(EkfUpdate, NonPositiveInnovationCovarianceIsReportedNotUsed) {
  Eigen::Matrix<double, 1, 1> P(0.0);
  const auto u =
      ekfUpdate<1, 1>(P, Eigen::Matrix<double, 1, 1>(1.0), Eigen::Matrix<double, 1, 1>(1.0),
                      Eigen::Matrix<double, 1, 1>(0.0));
  EXPECT_FALSE(u.accepted);
  EXPECT_TRUE(u.degenerate);
}

/// A random symmetric positive definite N x N matrix (fixed seed).
template <int N>
Eigen::Matrix<double, N, N> randomSpd(unsigned seed) {
  std::srand(seed);
  const Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::Random();
  return A * A.transpose() + 0.1 * Eigen::Matrix<double, N, N>::Identity();
}

TEST(EkfUpdate, CovarianceIsJosephsProductForAnyGain) {
  // The update associates Joseph's product to avoid N x N x N products; with a gain from a
  // different P_gain (not optimal for P) it must still equal the textbook expression.
  const Eigen::Matrix<double, 6, 6> P0 = randomSpd<6>(1);
  const Eigen::Matrix<double, 6, 6> P_gain = randomSpd<6>(2);
  Eigen::Matrix<double, 2, 6> H = Eigen::Matrix<double, 2, 6>::Random();
  const Eigen::Matrix2d R = randomSpd<2>(3);
  Eigen::Matrix<double, 6, 6> P = P0;
  const auto u = ekfUpdate<6, 2>(P, P_gain, Eigen::Vector2d(0.1, -0.2), H, R,
                                 std::numeric_limits<double>::infinity());
  ASSERT_TRUE(u.accepted);
  const Eigen::Matrix<double, 6, 2> K =
      P_gain * H.transpose() * (H * P_gain * H.transpose() + R).inverse();
  EXPECT_LT((u.gain - K).norm(), 1e-12 * K.norm());
  const Eigen::Matrix<double, 6, 6> I_KH = Eigen::Matrix<double, 6, 6>::Identity() - K * H;
  const Eigen::Matrix<double, 6, 6> joseph = I_KH * P0 * I_KH.transpose() + K * R * K.transpose();
  EXPECT_LT((P - joseph).norm(), 1e-12 * joseph.norm());
  EXPECT_NEAR(u.nis,
              Eigen::Vector2d(0.1, -0.2).dot((H * P0 * H.transpose() + R).inverse() *
                                             Eigen::Vector2d(0.1, -0.2)),
              1e-12);
}

}  // namespace omniloc
