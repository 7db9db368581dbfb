// The platform's pose from one stereo frame of mapped landmarks (thesis 5.7): the five disks
// of the thesis's lab, seen from 2-4 m.

#include "omniloc/camera/stereo_pose.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "omniloc/geometry/angle.hpp"
#include "support/statistics.hpp"

namespace omniloc {
namespace {

using testing::chiSquareQuantile;
using testing::kZ999;

/// The corner of a 5 m room: three disks on x = 5, two on y = 5.
LandmarkMap cornerMap() {
  return LandmarkMap(
      {{1, {5.0, 2.5}}, {2, {5.0, 3.5}}, {3, {5.0, 4.5}}, {4, {3.5, 5.0}}, {5, {4.5, 5.0}}});
}

StereoCamera headOnPlatform() {
  StereoCamera camera;  // the thesis's head, its example correction, V = 1 px^2
  camera.T_platform_camera = Pose2(0.3, 0.05, 0.1);
  return camera;
}

/// The platform at (2, 2) facing the corner (5, 5): the disks are 2.6 to 3.9 m from the head.
const Pose2 kTruth(2.0, 2.0, M_PI / 4.0 - 0.1);

/// One frame's readings of every landmark, with white noise of `std_px` on each column.
std::vector<StereoReading> frame(const StereoCamera& camera, const LandmarkMap& map, double std_px,
                                 std::mt19937_64& engine) {
  std::normal_distribution<double> noise(0.0, std_px);
  const Pose2 T_camera_world = (kTruth * camera.T_platform_camera).inverse();
  std::vector<StereoReading> readings;
  for (const Landmark& l : map.landmarks()) {
    const Eigen::Vector2d p = T_camera_world * l.p_world;
    const auto pixels = projectMeasured(camera, Eigen::Vector3d(p.x(), p.y(), 0.0));
    EXPECT_TRUE(pixels && insideImages(camera.intrinsics, *pixels)) << l.id;
    StereoReading r;
    r.landmark_id = l.id;
    r.pixels = *pixels;
    r.pixels.u_left += noise(engine);
    r.pixels.u_right += noise(engine);
    readings.push_back(r);
  }
  return readings;
}

Eigen::Vector3d poseError(const Pose2& estimate) {
  return {kTruth.x() - estimate.x(), kTruth.y() - estimate.y(),
          wrapAngle(kTruth.heading() - estimate.heading())};
}

TEST(StereoPose, NoiseFreeFrameGivesThePose) {
  std::mt19937_64 engine(1);
  const StereoCamera camera = headOnPlatform();
  const std::vector<StereoReading> readings = frame(camera, cornerMap(), 0.0, engine);
  const StereoPose pose =
      poseFromStereoFrame(camera, cornerMap(), readings.data(), readings.size());
  ASSERT_TRUE(pose.ok()) << describe(pose.status);
  EXPECT_LT(poseError(pose.T_world_platform).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(pose.landmarks_used, 5);
  EXPECT_EQ(pose.dof, 7);
  EXPECT_LT(pose.chi_square, 1e-12);
}

TEST(StereoPose, OneNoisyFrameIsWithinItsCovarianceAndCentimetres) {
  std::mt19937_64 engine(2);
  const StereoCamera camera = headOnPlatform();
  const std::vector<StereoReading> readings = frame(camera, cornerMap(), 1.0, engine);
  const StereoPose pose =
      poseFromStereoFrame(camera, cornerMap(), readings.data(), readings.size());
  ASSERT_TRUE(pose.ok()) << describe(pose.status);
  const Eigen::Vector3d e = poseError(pose.T_world_platform);
  EXPECT_LT(e.dot(pose.covariance.ldlt().solve(e)), chiSquareQuantile(3.0, kZ999 + 0.0));
  std::printf(
      "[ measured ] one frame, V = 1 px^2: error (%.4f m, %.4f m, %.3f deg); predicted std "
      "(%.4f m, %.4f m, %.3f deg); chi-square %.2f (bound %.2f, %d dof)\n",
      e.x(), e.y(), radToDeg(e.z()), std::sqrt(pose.covariance(0, 0)),
      std::sqrt(pose.covariance(1, 1)), radToDeg(std::sqrt(pose.covariance(2, 2))), pose.chi_square,
      pose.chi_square_bound, pose.dof);
}

struct MonteCarlo {
  double mean_nees = 0.0;  ///< of the pose error, 3 dof
  double mean_cost = 0.0;  ///< the solution's cost, 2 n - 3 = 7 dof
  int failed_chi_square = 0;
  double largest_position_error_m = 0.0;
  double largest_heading_error_rad = 0.0;
};

/// N frames with white noise of std_px on each column, the camera's V = std_px^2.
MonteCarlo monteCarlo(double std_px, int N, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  StereoCamera camera = headOnPlatform();
  camera.pixel_variance_left_px2 = camera.pixel_variance_right_px2 = std_px * std_px;
  const LandmarkMap map = cornerMap();
  MonteCarlo mc;
  for (int k = 0; k < N; ++k) {
    const std::vector<StereoReading> readings = frame(camera, map, std_px, engine);
    const StereoPose pose = poseFromStereoFrame(camera, map, readings.data(), readings.size());
    EXPECT_TRUE(pose.ok() || pose.status == StereoPoseStatus::kFailedChiSquare)
        << describe(pose.status);
    mc.failed_chi_square += pose.status == StereoPoseStatus::kFailedChiSquare ? 1 : 0;
    const Eigen::Vector3d e = poseError(pose.T_world_platform);
    mc.mean_nees += e.dot(pose.covariance.ldlt().solve(e)) / N;
    mc.mean_cost += pose.chi_square / N;
    mc.largest_position_error_m = std::max(mc.largest_position_error_m, e.head<2>().norm());
    mc.largest_heading_error_rad = std::max(mc.largest_heading_error_rad, std::abs(e.z()));
  }
  std::printf(
      "[ measured ] stereo pose, %.4g px noise: mean NEES %.3f (3 dof, band %.3f .. %.3f), mean "
      "cost %.3f (7 dof, band %.3f .. %.3f), %d of %d fail the 0.999 chi-square test, largest "
      "error %.4f m, %.3f deg\n",
      std_px, mc.mean_nees, chiSquareQuantile(3.0 * N, -kZ999) / N,
      chiSquareQuantile(3.0 * N, kZ999) / N, mc.mean_cost, chiSquareQuantile(7.0 * N, -kZ999) / N,
      chiSquareQuantile(7.0 * N, kZ999) / N, mc.failed_chi_square, N, mc.largest_position_error_m,
      radToDeg(mc.largest_heading_error_rad));
  return mc;
}

TEST(StereoPose, CovarianceCoversTheErrorWithOnePixelSquared) {
  // The thesis's V = 1 px^2, as noise drawn and as the model's: the pose's NEES in its band.
  // (5.4) is a linearisation: at 2.6-3.9 m the disparity's noise is 15 % of it, the points'
  // error is skewed (stereo_camera_test), and the cost's mean is ~15 % above 7 (measured, not
  // asserted: its band below is the check that it has not collapsed).
  const int N = 500;
  const MonteCarlo mc = monteCarlo(1.0, N, 3);
  EXPECT_GT(mc.mean_nees, chiSquareQuantile(3.0 * N, -kZ999) / N);
  EXPECT_LT(mc.mean_nees, chiSquareQuantile(3.0 * N, kZ999) / N);
  EXPECT_GT(mc.mean_cost, chiSquareQuantile(7.0 * N, -kZ999) / N);
}

TEST(StereoPose, ConsistentAndWithinCentimetresAtTheThesisImageNoise) {
  // The image noise the thesis measured (2.666e-3 px^2): the linearisation holds, so NEES and
  // cost are both in their bands, and every pose is within 2 cm and 0.5 deg (predicted std
  // ~3 mm and ~0.07 deg).
  const int N = 500;
  const MonteCarlo mc = monteCarlo(std::sqrt(2.666e-3), N, 4);
  EXPECT_GT(mc.mean_nees, chiSquareQuantile(3.0 * N, -kZ999) / N);
  EXPECT_LT(mc.mean_nees, chiSquareQuantile(3.0 * N, kZ999) / N);
  EXPECT_GT(mc.mean_cost, chiSquareQuantile(7.0 * N, -kZ999) / N);
  EXPECT_LT(mc.mean_cost, chiSquareQuantile(7.0 * N, kZ999) / N);
  EXPECT_LT(mc.largest_position_error_m, 0.02);
  EXPECT_LT(mc.largest_heading_error_rad, degToRad(0.5));
}

TEST(StereoPose, CovarianceAtThePredictionIsWhatMakesItCover) {
  // The thesis's form, (5.4) at the noisy readings, over the same draws: the NEES rises, since
  // a reading whose noise brings it near also claims to be precise.
  std::mt19937_64 engine(3);
  const StereoCamera camera = headOnPlatform();
  const LandmarkMap map = cornerMap();
  StereoPoseOptions at_readings;
  at_readings.covariance_passes = 0;
  const int N = 500;
  double nees_thesis = 0.0;
  double nees_ours = 0.0;
  for (int k = 0; k < N; ++k) {
    const std::vector<StereoReading> readings = frame(camera, map, 1.0, engine);
    for (const auto& [options, nees] :
         {std::pair<StereoPoseOptions, double*>{at_readings, &nees_thesis},
          {StereoPoseOptions{}, &nees_ours}}) {
      const StereoPose pose =
          poseFromStereoFrame(camera, map, readings.data(), readings.size(), options);
      const Eigen::Vector3d e = poseError(pose.T_world_platform);
      *nees += e.dot(pose.covariance.ldlt().solve(e)) / N;
    }
  }
  std::printf("[ measured ] mean NEES with (5.4) at the readings %.3f, at the prediction %.3f\n",
              nees_thesis, nees_ours);
  EXPECT_GT(nees_thesis, nees_ours);
}

TEST(StereoPose, SkipsUnknownLandmarksAndNeedsTwo) {
  std::mt19937_64 engine(4);
  const StereoCamera camera = headOnPlatform();
  std::vector<StereoReading> readings = frame(camera, cornerMap(), 0.0, engine);
  readings[0].landmark_id = -1;  // not identified
  readings[1].landmark_id = 42;  // not in the map
  StereoPose pose = poseFromStereoFrame(camera, cornerMap(), readings.data(), readings.size());
  EXPECT_TRUE(pose.ok());
  EXPECT_EQ(pose.landmarks_used, 3);
  EXPECT_EQ(pose.readings_skipped, 2);
  readings[2].landmark_id = -1;
  readings[3].landmark_id = -1;
  pose = poseFromStereoFrame(camera, cornerMap(), readings.data(), readings.size());
  EXPECT_EQ(pose.status, StereoPoseStatus::kTooFewLandmarks);
  EXPECT_EQ(pose.landmarks_used, 1);
}

TEST(StereoPose, AWrongAssociationFailsTheChiSquareTest) {
  std::mt19937_64 engine(5);
  const StereoCamera camera = headOnPlatform();
  std::vector<StereoReading> readings = frame(camera, cornerMap(), 1.0, engine);
  std::swap(readings[0].landmark_id, readings[4].landmark_id);
  const StereoPose pose =
      poseFromStereoFrame(camera, cornerMap(), readings.data(), readings.size());
  EXPECT_EQ(pose.status, StereoPoseStatus::kFailedChiSquare);
  EXPECT_GT(pose.chi_square, pose.chi_square_bound);
}

}  // namespace
}  // namespace omniloc
