#include "omniloc/filters/small_ldlt.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

namespace omniloc {

namespace {

template <int M>
Eigen::Matrix<double, M, M> spd(unsigned seed) {
  std::srand(seed);
  const Eigen::Matrix<double, M, M> A = Eigen::Matrix<double, M, M>::Random();
  return A * A.transpose() + 1e-3 * Eigen::Matrix<double, M, M>::Identity();
}

template <int M>
void expectSolvesLikeEigen(unsigned seed) {
  const Eigen::Matrix<double, M, M> S = spd<M>(seed);
  const Eigen::Matrix<double, M, 6> B = Eigen::Matrix<double, M, 6>::Random();
  const SmallLdlt<M> ldlt(S);
  ASSERT_TRUE(ldlt.positive());
  const Eigen::Matrix<double, M, 6> X = ldlt.solve(B);
  const Eigen::Matrix<double, M, 6> reference = S.ldlt().solve(B);
  // Both are backward stable: the residuals are at rounding level relative to S and X.
  EXPECT_LT((S * X - B).norm(), 1e-12 * S.norm() * X.norm());
  EXPECT_LT((X - reference).norm(), 1e-9 * reference.norm());
}

}  // namespace

TEST(SmallLdlt, SolvesLikeEigensPivotedLdlt) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    expectSolvesLikeEigen<1>(seed);
    expectSolvesLikeEigen<2>(seed);
    expectSolvesLikeEigen<3>(seed);
  }
}

TEST(SmallLdlt, PivotsAreTheLdltDiagonal) {
  Eigen::Matrix2d S;
  S << 4.0, 2.0, 2.0, 3.0;  // L = [1 0; 0.5 1], D = (4, 3 - 0.5 * 2)
  const SmallLdlt<2> ldlt(S);
  EXPECT_DOUBLE_EQ(ldlt.pivots()(0), 4.0);
  EXPECT_DOUBLE_EQ(ldlt.pivots()(1), 2.0);
}

TEST(SmallLdlt, RejectsMatricesThatAreNotPositiveDefinite) {
  Eigen::Matrix2d singular;
  singular << 1.0, 1.0, 1.0, 1.0;
  EXPECT_FALSE(SmallLdlt<2>(singular).positive());
  Eigen::Matrix2d indefinite;
  indefinite << 1.0, 2.0, 2.0, 1.0;
  EXPECT_FALSE(SmallLdlt<2>(indefinite).positive());
  EXPECT_FALSE(SmallLdlt<1>(Eigen::Matrix<double, 1, 1>(0.0)).positive());
  Eigen::Matrix2d not_finite = Eigen::Matrix2d::Identity();
  not_finite(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(SmallLdlt<2>(not_finite).positive());
}

}  // namespace omniloc
