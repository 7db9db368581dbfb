// Monte Carlo consistency of the augmented EKF: a platform drives a 20 s arc past five landmarks
// with increments drawn from their stated covariance and stereo points drawn from theirs, images
// at 2 Hz processed 72 ms after their exposure (flushTo the exposure, then the updates). The
// model is the filter's own, so this shows the code is right (Jacobians, deferred propagation,
// the fixed-lag window, entry and removal, the Joseph update), not that the model fits a robot.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "omniloc/filters/augmented_filter.hpp"
#include "omniloc/filters/chi_square.hpp"
#include "omniloc/geometry/angle.hpp"
#include "support/statistics.hpp"

namespace omniloc {
namespace {

constexpr double kOdometryPeriod = 0.008;
constexpr int kSteps = 2500;           // 20 s at 125 Hz
constexpr int kFrameEvery = 62;        // about 2 Hz
constexpr int kDelaySteps = 9;         // 72 ms from exposure to arrival
constexpr int kCheckpointEvery = 250;  // 10 checkpoints
constexpr int kRuns = 200;

struct Landmark {
  int id;
  Eigen::Vector2d p_world;
};

/// Five landmarks 1.2 m inside the arc (radius 6 m around (0, 6)), each in view for 6 to 15
/// images, together covering the whole run.
std::vector<Landmark> landmarks() {
  std::vector<Landmark> out;
  int id = 0;
  for (double a : {0.4, 0.6, 0.8, 1.0, 1.2}) {
    out.push_back({id++, Eigen::Vector2d(4.8 * std::sin(a), 6.0 - 4.8 * std::cos(a))});
  }
  return out;
}

/// A stereo point's covariance: 2 cm along the line of sight, 0.5 cm across it.
Eigen::Matrix2d stereoCovariance(const Eigen::Vector2d& p_platform) {
  const Rotation2 R(std::atan2(p_platform.y(), p_platform.x()));
  const Eigen::Matrix2d D = Eigen::Vector2d(4e-4, 2.5e-5).asDiagonal();
  return R.matrix() * D * R.matrix().transpose();
}

bool visible(const Eigen::Vector2d& p_platform) {
  return p_platform.x() > 0.3 && p_platform.norm() < 3.5 &&
         std::abs(std::atan2(p_platform.y(), p_platform.x())) < degToRad(50.0);
}

Eigen::Vector2d draw(const Eigen::Matrix2d& C, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Matrix2d L = C.llt().matrixL();
  return L * Eigen::Vector2d(n(rng), n(rng));
}

TEST(AugmentedConsistency, PoseNeesStaysInItsChiSquareBandDrivingPastFiveLandmarks) {
  const std::vector<Landmark> map = landmarks();
  const Increment2 u_true{0.3 * kOdometryPeriod, 0.0, 0.05 * kOdometryPeriod};
  const Eigen::Vector3d sigma_u(2e-4, 1e-4, 3e-4);  // per step [m, m, rad]
  const Eigen::Matrix3d Q = sigma_u.cwiseAbs2().asDiagonal();
  const Eigen::Matrix3d P0 = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  AugmentedFilterConfig config;
  config.acceleration_noise = false;  // the truth moves exactly with constant twist
  AugmentedFilter filter(config);

  constexpr int kCheckpoints = kSteps / kCheckpointEvery;
  std::vector<double> nees_sum(kCheckpoints, 0.0);
  double final_heading_variance = 0.0;
  std::uint64_t updates = 0;
  std::uint64_t added = 0;
  std::uint64_t removed = 0;
  for (int run = 0; run < kRuns; ++run) {
    std::mt19937 rng(1000 + run);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<Pose2> truth{Pose2()};
    const Eigen::Vector3d e0 =
        P0.diagonal().cwiseSqrt().cwiseProduct(Eigen::Vector3d(n(rng), n(rng), n(rng)));
    filter.initialise(0.0, Pose2(e0.x(), e0.y(), e0.z()), P0);
    for (int k = 1; k <= kSteps; ++k) {
      truth.push_back(truth.back() * exp(u_true));
      const Eigen::Vector3d w = sigma_u.cwiseProduct(Eigen::Vector3d(n(rng), n(rng), n(rng)));
      filter.predict(k * kOdometryPeriod, Increment2::fromVector(u_true.vector() + w), Q);
      const int exposure = k - kDelaySteps;
      if (exposure > 0 && exposure % kFrameEvery == 0) {
        const auto frame = static_cast<std::uint64_t>(exposure / kFrameEvery);
        filter.flushTo(exposure * kOdometryPeriod);
        filter.setFrameIndex(frame);
        for (const Landmark& l : map) {
          const Eigen::Vector2d p_true = truth[exposure].inverse() * l.p_world;
          if (!visible(p_true)) {
            continue;
          }
          const Eigen::Matrix2d R = stereoCovariance(p_true);
          const Eigen::Vector2d z = p_true + draw(R, rng);
          if (const auto slot = filter.findLandmark(l.id)) {
            filter.updateLandmark(*slot, z, R);
          } else {
            filter.addLandmark(l.id, z, R);
          }
        }
        filter.removeStale(frame, 2);
      }
      if (k % kCheckpointEvery == 0) {
        const Pose2 estimate = filter.pose();
        const Eigen::Vector3d e(truth[k].x() - estimate.x(), truth[k].y() - estimate.y(),
                                angleDifference(truth[k].heading(), estimate.heading()));
        nees_sum[k / kCheckpointEvery - 1] += e.dot(filter.poseCovariance().ldlt().solve(e));
      }
    }
    final_heading_variance += filter.poseCovariance()(2, 2) / kRuns;
    updates += filter.counters().updates;
    added += filter.counters().added;
    removed += filter.counters().removed;
  }
  // Each checkpoint's sum over the runs is chi-square with 3 kRuns dof for a consistent filter;
  // the band is two-sided 99.9 % for all ten checkpoints together (Bonferroni).
  const double z = normalQuantile(1.0 - 0.001 / (2.0 * kCheckpoints));
  const double lo = testing::chiSquareQuantile(3.0 * kRuns, -z);
  const double hi = testing::chiSquareQuantile(3.0 * kRuns, z);
  for (int c = 0; c < kCheckpoints; ++c) {
    RecordProperty("mean_nees_" + std::to_string(c), std::to_string(nees_sum[c] / kRuns));
    EXPECT_GT(nees_sum[c], lo) << "checkpoint " << c << " mean NEES " << nees_sum[c] / kRuns;
    EXPECT_LT(nees_sum[c], hi) << "checkpoint " << c << " mean NEES " << nees_sum[c] / kRuns;
  }
  // Every landmark was entered, tracked and dropped behind; tracking them held the heading
  // well below dead reckoning's kSteps sigma_psi^2.
  EXPECT_EQ(added, 5u * kRuns);
  EXPECT_GE(removed, 4u * kRuns);
  EXPECT_GT(updates, 20u * kRuns);
  RecordProperty("final_heading_variance_over_dead_reckoning",
                 std::to_string(final_heading_variance / (kSteps * Q(2, 2))));
  EXPECT_LT(final_heading_variance, 0.5 * kSteps * Q(2, 2));
}

}  // namespace
}  // namespace omniloc
