#include "omniloc/estimator/landmark_initialisation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <random>
#include <vector>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/sensors/range_bearing_model.hpp"

namespace omniloc {

namespace {

const Pose2 kMount(0.2, 0.0, 0.0);

InitialSighting sightingFrom(const Pose2& T_world_then, const Pose2& T_world_now,
                             const Eigen::Vector2d& landmark, const Eigen::Vector2d& noise) {
  InitialSighting s;
  s.measurement.kind = MeasurementKind::kRangeBearing;
  s.measurement.T_platform_sensor = kMount;
  s.measurement.p_target_world = landmark;
  s.measurement.z = predictRangeBearing(T_world_then, kMount, landmark) + noise;
  s.measurement.R = Eigen::Vector2d(0.05 * 0.05, 0.01 * 0.01).asDiagonal();
  s.T_now_then = T_world_now.between(T_world_then);
  return s;
}

const std::vector<Eigen::Vector2d> kLandmarks{{4.0, 1.0}, {3.0, -2.0}, {6.0, 3.0}};

}  // namespace

TEST(LandmarkInitialisation, ExactSightingsGiveTheExactPose) {
  const Pose2 now(1.0, 0.5, 0.4);
  const Pose2 then(0.9, 0.45, 0.35);  // a little earlier, moving
  std::vector<InitialSighting> s{sightingFrom(then, now, kLandmarks[0], {0, 0}),
                                 sightingFrom(now, now, kLandmarks[1], {0, 0})};
  const std::optional<InitialPose> pose = poseFromSightings(s.data(), s.size());
  ASSERT_TRUE(pose);
  EXPECT_NEAR(pose->T_world_platform.x(), 1.0, 1e-9);
  EXPECT_NEAR(pose->T_world_platform.y(), 0.5, 1e-9);
  EXPECT_NEAR(pose->T_world_platform.heading(), 0.4, 1e-9);
  EXPECT_GT(pose->covariance.determinant(), 0.0);
}

TEST(LandmarkInitialisation, OneLandmarkLeavesThePoseFree) {
  const Pose2 now(1.0, 0.5, 0.4);
  std::vector<InitialSighting> s{sightingFrom(now, now, kLandmarks[0], {0, 0}),
                                 sightingFrom(now, now, kLandmarks[0], {0.01, 0})};
  EXPECT_FALSE(poseFromSightings(s.data(), s.size()));
}

TEST(LandmarkInitialisation, ErrorIsWithinItsCovariance) {
  // NEES of the solution over noisy trials: chi-square with 3 dof, mean 3. 400 trials put the
  // mean's 99.9 % band at 3 +- 3.29 sqrt(6 / 400) = [2.60, 3.40].
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const Pose2 now(1.0, 0.5, 0.4);
  double sum = 0.0;
  const int trials = 400;
  for (int k = 0; k < trials; ++k) {
    std::vector<InitialSighting> s;
    for (const Eigen::Vector2d& l : kLandmarks) {
      s.push_back(sightingFrom(now, now, l, {0.05 * n(rng), 0.01 * n(rng)}));
    }
    const std::optional<InitialPose> pose = poseFromSightings(s.data(), s.size(), 1.0 - 1e-9);
    ASSERT_TRUE(pose);
    const Eigen::Vector3d e(now.x() - pose->T_world_platform.x(),
                            now.y() - pose->T_world_platform.y(),
                            angleDifference(now.heading(), pose->T_world_platform.heading()));
    sum += e.dot(pose->covariance.ldlt().solve(e));
  }
  EXPECT_NEAR(sum / trials, 3.0, 0.40);
}

TEST(LandmarkInitialisation, AWrongAssociationFailsTheChiSquareTest) {
  const Pose2 now(1.0, 0.5, 0.4);
  std::vector<InitialSighting> s;
  for (const Eigen::Vector2d& l : kLandmarks) {
    s.push_back(sightingFrom(now, now, l, {0, 0}));
  }
  s[2].measurement.p_target_world = Eigen::Vector2d(5.0, -4.0);  // the sighting was of another
  EXPECT_FALSE(poseFromSightings(s.data(), s.size()));
}

}  // namespace omniloc
