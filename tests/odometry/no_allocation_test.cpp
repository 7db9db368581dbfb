// Proves the per-sample path allocates nothing: global operator new is counted.

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <new>

#include "omniloc/camera/stereo_camera.hpp"
#include "omniloc/estimator/estimator.hpp"
#include "omniloc/odometry/dead_reckoning.hpp"
#include "support/counted_allocations.hpp"
#include "support/tracker_fixtures.hpp"

using omniloc::testing::g_allocations;

namespace omniloc {

TEST(NoAllocation, DeadReckoningPerSample) {
  for (KinematicsMethod method : {KinematicsMethod::kLeastSquares, KinematicsMethod::kAveraging}) {
    DeadReckoning dr(OdometryModel(thesisPlatform(), method, {}), Pose2());
    OdometrySample s;
    s.module_count = 4;
    dr.addOdometry(s);
    const long before = g_allocations.load();
    for (int k = 1; k <= 1000; ++k) {
      s.t_s = k * 0.008;
      for (int i = 0; i < 4; ++i) {
        s.drive_rad[i] += 0.05 + 0.001 * i;
        s.steer_rad[i] = 0.1 * std::sin(0.01 * k + i);
      }
      ASSERT_EQ(dr.addOdometry(s), SampleOutcome::kPropagated);
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << toString(method);
  }
}

TEST(NoAllocation, FusedEstimatorPerSampleIncludingLateFixes) {
  // A 7 x 7 grid with no distortion, so fixes are calibrated (and the table is used).
  const TrackerGrid grid = testing::undistortedThesisGrid(1e-5);
  Estimator estimator(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}),
                      FusionSettings{}, TrackerCalibration(grid, 0.01), Pose2(2.0, 2.0, 0.0));
  OdometrySample s;
  s.module_count = 4;
  estimator.addGyro({0.0, 0.0});
  estimator.addOdometry(s);
  const long before = g_allocations.load();
  for (int k = 1; k <= 3000; ++k) {
    s.t_s = k * 0.008;
    for (int i = 0; i < 4; ++i) {
      s.drive_rad[i] += 0.01;
    }
    estimator.addGyro({s.t_s, 0.0});
    ASSERT_EQ(estimator.addOdometry(s), SampleOutcome::kPropagated);
    if (k % 4 == 0 && k > 40) {  // fixes 180 ms late, as the tracker delivers them
      const double x = 2.0 + 0.0005 * (k - 22);
      estimator.addTracker({s.t_s, Eigen::Vector2d(x, 2.0)});
    }
  }
  EXPECT_GT(estimator.counters().of(AbsoluteSensor::kTracker).applied, 500u);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(NoAllocation, TwistAndLandmarksPerSampleIncludingInitialisation) {
  // A twist log 0.2 s ahead of the motion (so every sighting is late and replayed), the pose
  // found from the first sightings, then sightings of four landmarks, one of them off the map.
  FusionSettings settings;
  settings.use_gyro = false;
  settings.use_tracker = false;
  settings.landmarks.use = true;
  settings.landmarks.map = LandmarkMap({{1, {5.0, 0.0}}, {2, {0.0, 5.0}}, {3, {-5.0, 0.0}}});
  TwistParameters twist;
  twist.latency_s = 0.2;
  twist.scale_angular_std = 0.01;
  Estimator estimator(IncrementSource(twist), settings, std::nullopt, std::nullopt);
  estimator.addTwist({0.0, 0.0, 0.0, 0.0});
  const long before = g_allocations.load();
  for (int k = 1; k <= 3000; ++k) {
    const double t = 0.02 * k;
    estimator.addTwist({t, 0.0, 0.0, 0.01});  // turning slowly on the spot at the origin
    if (k % 10 == 0 && k > 20) {
      const double psi = 0.01 * (t - 0.2);  // the heading at the sighting (the log leads)
      for (int id : {1, 2, 3, 4}) {
        const Eigen::Vector2d l = id == 1   ? Eigen::Vector2d(5, 0)
                                  : id == 2 ? Eigen::Vector2d(0, 5)
                                            : Eigen::Vector2d(-5, 0);
        estimator.addLandmark({t, id, l.norm(), std::atan2(l.y(), l.x()) - psi});
      }
    }
  }
  const EstimatorCounters counters = estimator.counters();
  const MeasurementCounters& c = counters.of(AbsoluteSensor::kLandmarks);
  EXPECT_TRUE(estimator.initialised());
  EXPECT_GT(c.applied, 500u);
  EXPECT_GT(c.unknown_landmark, 200u);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

/// One stereo frame of the landmarks in `map` seen from a platform at T_world_platform: ids known
/// (or -1 to have the estimator associate them).
std::size_t stereoFrame(const StereoCamera& camera, const LandmarkMap& map,
                        const Pose2& T_world_platform, double t_arrival_s, std::int64_t frame,
                        bool identified, std::array<StereoReading, 8>& out) {
  std::size_t n = 0;
  const Pose2 T_world_camera = T_world_platform * camera.T_platform_camera;
  for (const Landmark& l : map.landmarks()) {
    const Eigen::Vector2d p = T_world_camera.inverse() * l.p_world;
    const std::optional<StereoPixels> px =
        projectMeasured(camera, Eigen::Vector3d(p.x(), p.y(), 0.0));
    if (px && insideImages(camera.intrinsics, *px) && n < out.size()) {
      out[n++] = StereoReading{t_arrival_s, frame, identified ? l.id : -1, *px};
    }
  }
  return n;
}

TEST(NoAllocation, StereoFramesPerSampleBothFilters) {
  // Driving slowly towards five landmarks 3-4 m ahead; frames at 2 Hz arriving 0.1 s late. The
  // first frame's check of the start (motion solving, which allocates its point list once) is
  // done before counting; every later frame, odometry sample and landmark entry allocates
  // nothing, the augmented filter's state changing size included.
  const LandmarkMap map(
      {{1, {4.0, -1.5}}, {2, {4.5, -0.5}}, {3, {4.0, 0.5}}, {4, {3.5, 1.5}}, {5, {4.2, 1.0}}});
  for (const StereoLandmarkFilter filter :
       {StereoLandmarkFilter::kAugmented, StereoLandmarkFilter::kMap}) {
    for (const bool identified : {true, false}) {
      FusionSettings settings;
      settings.use_gyro = false;
      settings.use_tracker = false;
      settings.stereo.use = true;
      settings.stereo.filter = filter;
      settings.stereo.map = map;
      settings.stereo.camera.delay_s = 0.1;
      settings.stereo.camera.pixel_variance_left_px2 = 0.02;
      settings.stereo.camera.pixel_variance_right_px2 = 0.02;
      TwistParameters twist;
      Estimator estimator(IncrementSource(twist), settings, std::nullopt,
                          PoseEstimate{0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-4});
      std::array<StereoReading, 8> readings{};
      const double v = 0.05;  // m/s, forward
      estimator.addTwist({0.0, v, 0.0, 0.0});
      long before = 0;
      for (int k = 1; k <= 2000; ++k) {  // 40 s at 50 Hz
        const double t = 0.02 * k;
        estimator.addTwist({t, v, 0.0, 0.0});
        if (k % 25 == 5) {  // exposed at t - 0.1
          const Pose2 then(v * (t - 0.1), 0.0, 0.0);
          const std::size_t n =
              stereoFrame(settings.stereo.camera, map, then, t, k / 25, identified, readings);
          estimator.addStereoFrame(readings.data(), n);
          if (before == 0) {
            before = g_allocations.load();  // after the first frame
          }
        }
      }
      const EstimatorCounters counters = estimator.counters();
      const MeasurementCounters& c = counters.of(AbsoluteSensor::kStereo);
      EXPECT_GT(c.applied, 300u) << toString(filter) << identified << " rejected (range) "
                                 << c.rejected_range << " unknown " << c.unknown_landmark
                                 << " ambiguous " << c.ambiguous << " gated " << c.gated;
      EXPECT_EQ(g_allocations.load() - before, 0) << toString(filter) << identified;
    }
  }
}

}  // namespace omniloc
