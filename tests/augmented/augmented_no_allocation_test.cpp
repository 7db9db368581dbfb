// Proves the augmented filter allocates nothing after construction: global operator new is
// counted (so this test is a binary of its own).

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "omniloc/filters/augmented_filter.hpp"
#include "support/counted_allocations.hpp"

using omniloc::testing::g_allocations;

namespace omniloc {

TEST(AugmentedNoAllocation, PredictFlushUpdateAddRemoveAllocateNothing) {
  AugmentedFilterConfig config;
  config.max_landmarks = 20;
  config.pending_capacity = 64;  // small, so that the ring also overflows (a forced flush)
  AugmentedFilter filter(config);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 1e-4;
  const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity() * 1e-8;
  const long before = g_allocations.load();
  filter.initialise(0.0, Pose2(1.0, 2.0, 0.5), Eigen::Matrix3d::Identity() * 1e-4);
  int next_id = 0;
  for (int k = 1; k <= 5000; ++k) {
    filter.predict(k * 0.008, Increment2{0.002, 0.0001, 0.001 * std::sin(0.01 * k)}, Q);
    if (k % 62 != 0 || k > 4000) {
      continue;  // after 4000, only predicts: the ring overflows
    }
    const auto frame = static_cast<std::uint64_t>(k / 62);
    filter.flushTo((k - 9) * 0.008);
    filter.setFrameIndex(frame);
    for (std::size_t i = 0; i < filter.landmarkCount(); ++i) {
      const Eigen::Vector2d z = filter.landmark(i).p_platform + Eigen::Vector2d(0.003, -0.002);
      filter.updateLandmark(i, z, R);
    }
    filter.addLandmark(next_id, {2.0, 0.1 * (next_id % 7)}, R);
    filter.addLandmark(-1, {3.0, -0.5}, R);
    ++next_id;
    filter.updateMapLandmark({4.0, 3.0}, Eigen::Matrix2d::Identity() * 1e-6,
                             mapLandmarkInPlatform(filter.flushedPose(), {4.0, 3.0}), R);
    filter.updatePositionFix(filter.flushedPose().translation(), R, Eigen::Vector2d(0.1, 0.0));
    if (filter.landmarkCount() > 12) {
      filter.removeLandmark(3);
    }
    filter.removeStale(frame, 5);
    (void)filter.findLandmark(next_id - 1);
    (void)filter.pose();
    (void)filter.poseCovariance();
  }
  filter.flush();
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(filter.counters().updates, 300u);
  EXPECT_GT(filter.counters().removed, 20u);
  EXPECT_GT(filter.counters().forced_flushes, 0u);
}

}  // namespace omniloc
