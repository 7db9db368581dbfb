// Motion solving (thesis 5.5-5.8): orthogonal Procrustes and the weighted Gauss-Newton.

#include "omniloc/geometry/point_registration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <random>
#include <stdexcept>

#include "omniloc/geometry/angle.hpp"
#include "support/numerical_jacobian.hpp"
#include "support/statistics.hpp"

namespace omniloc {
namespace {

using testing::chiSquareQuantile;
using testing::kZ999;
using testing::matricesNear;
using testing::numericalJacobian;

std::vector<Eigen::Vector2d> cloud() {
  return {{2.0, 0.5}, {3.0, -1.0}, {2.5, 1.5}, {4.0, 0.2}, {3.2, 2.1}};
}

/// Pairs p_a = T_a_b p_b without noise, with the given covariances.
std::vector<PointPair> exactPairs(const Pose2& T_a_b, const Eigen::Matrix2d& C_a,
                                  const Eigen::Matrix2d& C_b) {
  std::vector<PointPair> pairs;
  for (const Eigen::Vector2d& p_b : cloud()) {
    pairs.push_back({T_a_b * p_b, p_b, C_a, C_b});
  }
  return pairs;
}

/// The pose's error, truth minus estimate, as (x, y, wrapped psi).
Eigen::Vector3d poseError(const Pose2& truth, const Pose2& estimate) {
  return {truth.x() - estimate.x(), truth.y() - estimate.y(),
          wrapAngle(truth.heading() - estimate.heading())};
}

TEST(Procrustes, RecoversAnExactPoseAtAnyHeading) {
  for (double heading : {0.0, 0.4, -2.0, M_PI - 1e-9, -M_PI + 1e-9, M_PI}) {
    const Pose2 T(1.5, -0.7, heading);
    const Pose2 found =
        procrustes(exactPairs(T, Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Identity()));
    EXPECT_TRUE(matricesNear(poseError(T, found), Eigen::Vector3d::Zero(), 1e-12)) << heading;
  }
}

TEST(Procrustes, KeepsARotationWhenTheBestOrthogonalMapIsAReflection) {
  // Frame a holds the mirror image of frame b: the unconstrained optimum is the reflection.
  // The result must be a rotation, and the best one: no angle on a fine scan does better.
  std::vector<PointPair> pairs;
  for (const Eigen::Vector2d& p : cloud()) {
    pairs.push_back(
        {Eigen::Vector2d(p.x(), -p.y()), p, Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Identity()});
  }
  const Pose2 found = procrustes(pairs);
  const auto cost = [&](const Pose2& T) {
    double c = 0.0;
    for (const PointPair& pair : pairs) {
      c += (pair.p_a - T * pair.p_b).squaredNorm();
    }
    return c;
  };
  const Eigen::Matrix2d R = found.rotation().matrix();
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  for (double psi = -M_PI; psi < M_PI; psi += 1e-3) {
    // For a given rotation the best translation is from the means; procrustes uses the same.
    Eigen::Vector2d mean_a = Eigen::Vector2d::Zero();
    Eigen::Vector2d mean_b = Eigen::Vector2d::Zero();
    for (const PointPair& pair : pairs) {
      mean_a += pair.p_a / 5.0;
      mean_b += pair.p_b / 5.0;
    }
    const Rotation2 Rs(psi);
    EXPECT_GE(cost(Pose2(mean_a - Rs * mean_b, Rs)), cost(found) - 1e-9) << psi;
  }
}

TEST(Procrustes, TwoPointsOrCollinearPointsFixThePlanarPose) {
  const Pose2 T(0.2, 0.3, 1.1);
  for (int n : {2, 4}) {
    std::vector<PointPair> pairs;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p_b(1.0 + k, 0.5 + 0.5 * k);  // on one line
      pairs.push_back({T * p_b, p_b, Eigen::Matrix2d::Zero(), 0.01 * Eigen::Matrix2d::Identity()});
    }
    EXPECT_TRUE(matricesNear(poseError(T, procrustes(pairs)), Eigen::Vector3d::Zero(), 1e-12));
    const Registration r = registerPoints(pairs);
    EXPECT_TRUE(matricesNear(poseError(T, r.T_a_b), Eigen::Vector3d::Zero(), 1e-12));
    EXPECT_TRUE(r.covariance.allFinite());
    EXPECT_GT(r.covariance.determinant(), 0.0);
  }
}

void expectRegistrationRefused(const std::vector<PointPair>& pairs, const std::string& reason) {
  try {
    registerPoints(pairs);
    ADD_FAILURE() << "accepted; expected: " << reason;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
  }
}

TEST(Registration, RefusesInputThatDoesNotFixAPose) {
  const Eigen::Matrix2d C = 0.01 * Eigen::Matrix2d::Identity();
  const PointPair one{{1.0, 2.0}, {0.5, 0.5}, C, C};
  expectRegistrationRefused({}, "at least 2 point pairs");
  expectRegistrationRefused({one}, "at least 2 point pairs to fix a planar pose, got 1");
  expectRegistrationRefused({one, {{1.0, 2.0}, {1.5, 0.5}, C, C}}, "points of frame a coincide");
  expectRegistrationRefused({one, {{3.0, 2.0}, {0.5, 0.5}, C, C}}, "points of frame b coincide");
  expectRegistrationRefused({one, {{3.0, NAN}, {1.5, 0.5}, C, C}}, "pair 1 has a non-finite");
  PointPair no_covariance = one;
  no_covariance.C_a = no_covariance.C_b = Eigen::Matrix2d::Zero();
  expectRegistrationRefused({no_covariance, {{3.0, 2.0}, {1.5, 0.5}, C, C}},
                            "pair 0: C_a + R C_b R^T");
}

TEST(Registration, ResidualJacobianMatchesNumerical) {
  const PointPair pair{{3.0, -1.0}, {2.2, 0.4}, Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero()};
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.5, 0.2, 0.3), Eigen::Vector3d(-1.0, 2.0, 3.0),
                                   Eigen::Vector3d(0.0, 0.0, -M_PI / 2.0)}) {
    Eigen::Matrix<double, 2, 3> J;
    registrationResidual(Pose2(x(0), x(1), x(2)), pair, &J);
    const auto f = [&](const Eigen::Vector3d& v) {
      return registrationResidual(Pose2(v(0), v(1), v(2)), pair);
    };
    EXPECT_TRUE(matricesNear(J, numericalJacobian<2, 3>(f, x), 1e-8));
  }
}

/// Noisy pairs: p_b with anisotropic noise C_b (depth-like, along each point's ray), p_a with
/// the map's isotropic C_a.
std::vector<PointPair> noisyPairs(const Pose2& T_a_b, std::mt19937_64& engine) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<PointPair> pairs;
  for (const Eigen::Vector2d& p : cloud()) {
    const Eigen::Vector2d ray = p.normalized();
    const Eigen::Vector2d across(-ray.y(), ray.x());
    const double along_std = 0.05 * p.norm();
    const Eigen::Matrix2d C_b =
        along_std * along_std * ray * ray.transpose() + 1e-4 * across * across.transpose();
    const Eigen::Matrix2d C_a = 1e-4 * Eigen::Matrix2d::Identity();
    const Eigen::Vector2d noise_b = along_std * unit(engine) * ray + 1e-2 * unit(engine) * across;
    const Eigen::Vector2d noise_a(1e-2 * unit(engine), 1e-2 * unit(engine));
    pairs.push_back({T_a_b * p + noise_a, p + noise_b, C_a, C_b});
  }
  return pairs;
}

/// The cost (5.8) in frame a with W re-evaluated at each pose: the function Gauss-Newton must
/// minimise.
double cost(const std::vector<PointPair>& pairs, const Pose2& T) {
  double c = 0.0;
  const Eigen::Matrix2d R = T.rotation().matrix();
  for (const PointPair& pair : pairs) {
    const Eigen::Vector2d eps = pair.p_a - T * pair.p_b;
    c += eps.dot((pair.C_a + R * pair.C_b * R.transpose()).ldlt().solve(eps));
  }
  return c;
}

TEST(Registration, GaussNewtonMinimisesTheWeightedCost) {
  std::mt19937_64 engine(3);
  const Pose2 truth(1.0, 2.0, 0.7);
  const std::vector<PointPair> pairs = noisyPairs(truth, engine);
  const Registration r = registerPoints(pairs);
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 10);
  EXPECT_EQ(r.dof, 7);
  EXPECT_NEAR(r.cost, cost(pairs, r.T_a_b), 1e-12 * r.cost);
  // The gradient of (5.8), W's dependence on R included, vanishes at the solution.
  const auto f = [&](const Eigen::Matrix<double, 3, 1>& v) {
    return Eigen::Matrix<double, 1, 1>(cost(pairs, Pose2(v(0), v(1), v(2))));
  };
  const Eigen::Matrix<double, 1, 3> gradient = numericalJacobian<1, 3>(f, r.T_a_b.vector(), 1e-6);
  EXPECT_LT(gradient.cwiseAbs().maxCoeff(), 1e-6) << gradient;
  // And the weighting matters: Procrustes alone costs more.
  EXPECT_GT(cost(pairs, procrustes(pairs)), r.cost);
}

TEST(Registration, CovarianceAndCostAreConsistentOverMonteCarlo) {
  // 500 draws: the pose error's NEES (3 dof) and the cost (2 n - 3 = 7 dof) in their bands.
  std::mt19937_64 engine(5);
  const Pose2 truth(-0.5, 3.0, -2.4);
  const int N = 500;
  double nees = 0.0;
  double costs = 0.0;
  for (int k = 0; k < N; ++k) {
    const Registration r = registerPoints(noisyPairs(truth, engine));
    ASSERT_TRUE(r.converged);
    const Eigen::Vector3d e = poseError(truth, r.T_a_b);
    nees += e.dot(r.covariance.ldlt().solve(e));
    costs += r.cost;
  }
  EXPECT_GT(nees / N, chiSquareQuantile(3.0 * N, -kZ999) / N);
  EXPECT_LT(nees / N, chiSquareQuantile(3.0 * N, kZ999) / N);
  EXPECT_GT(costs / N, chiSquareQuantile(7.0 * N, -kZ999) / N);
  EXPECT_LT(costs / N, chiSquareQuantile(7.0 * N, kZ999) / N);
  std::printf(
      "[ measured ] registration: mean NEES %.3f (3 dof), mean cost %.3f (7 dof), %d draws\n",
      nees / N, costs / N, N);
}

}  // namespace
}  // namespace omniloc
