#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "omniloc/vision/landmark_blobs.hpp"
#include "omniloc/vision/stereo_extraction.hpp"
#include "vision/vision_fixtures.hpp"

namespace omniloc::vision {

namespace {

using testing::fullyVisibleDisk;
using testing::renderPair;
using testing::testCamera;

/// The poses of the accuracy test: facing the wall x = 5 or y = 5 from 1.5 m to 5 m, the head
/// turned up to 0.35 rad off the wall's normal.
std::vector<Pose2> posesFacingTheLandmarks() {
  std::vector<Pose2> poses;
  for (double distance : {1.5, 2.0, 3.0, 4.0, 5.0}) {
    for (double heading_offset : {-0.35, 0.0, 0.35}) {
      for (double lateral : {2.6, 3.5, 4.3}) {
        poses.emplace_back(5.0 - distance, lateral, heading_offset);  // wall x = 5
      }
      for (double lateral : {3.3, 4.2}) {  // wall y = 5
        poses.emplace_back(lateral, 5.0 - distance, 1.5707963267948966 + heading_offset);
      }
    }
  }
  return poses;
}

struct Score {
  int expected = 0;  ///< fully visible disks
  int found = 0;     ///< of those, matched within 1 px in both images
  int false_readings = 0;
  double sum_squared_error_px2 = 0.0;  ///< over the four coordinates of each found reading
  int coordinates = 0;
  double rms() const { return std::sqrt(sum_squared_error_px2 / coordinates); }
};

double squaredError(const StereoPixels& a, const StereoPixels& b) {
  return std::pow(a.u_left - b.u_left, 2) + std::pow(a.v_left - b.v_left, 2) +
         std::pow(a.u_right - b.u_right, 2) + std::pow(a.v_right - b.v_right, 2);
}

/// Scores one frame: each fully visible disk must be among the readings; a reading near no
/// disk's centre (visible or not) is false.
void score(const StereoScene& scene, const StereoCamera& camera, const Pose2& pose,
           const std::vector<StereoPixels>& readings, Score& s) {
  for (const LandmarkDisk& disk : scene.disks) {
    const std::optional<StereoPixels> truth = fullyVisibleDisk(disk, camera, pose);
    if (!truth) {
      continue;
    }
    ++s.expected;
    for (const StereoPixels& reading : readings) {
      const double e2 = squaredError(reading, *truth);
      if (e2 < 4.0) {
        ++s.found;
        s.sum_squared_error_px2 += e2;
        s.coordinates += 4;
        break;
      }
    }
  }
  for (const StereoPixels& reading : readings) {
    bool explained = false;
    for (const LandmarkDisk& disk : scene.disks) {
      const std::optional<StereoPixels> centre = testing::diskCentreReading(disk, camera, pose);
      explained = explained || (centre && squaredError(reading, *centre) < 16.0);
    }
    if (!explained) {
      ++s.false_readings;
      std::printf("[ false    ] platform (%.2f, %.2f, %.2f): reading (%.2f, %.2f | %.2f, %.2f)\n",
                  pose.x(), pose.y(), pose.heading(), reading.u_left, reading.v_left,
                  reading.u_right, reading.v_right);
    }
  }
}

}  // namespace

TEST(LandmarkExtraction, FindsAndLocatesFullyVisibleDisksFrom1_5To5m) {
  const StereoScene scene = thesisStereoScene();
  const StereoCamera camera = testCamera();
  const ImageEffects effects;  // the defaults: blur, noise, uneven lighting, supersampling
  Score s;
  ExtractionCounters counters;
  std::int64_t frame = 0;
  for (const Pose2& pose : posesFacingTheLandmarks()) {
    const testing::RenderedPair pair = renderPair(scene, camera, pose, effects, 11, frame++);
    const StereoExtraction out = extractStereoLandmarks(pair.left, pair.right, camera);
    counters += out.counters;
    score(scene, camera, pose, out.landmarks, s);
  }
  std::printf(
      "[ accuracy ] %d of %d fully visible disks found, centroid RMS %.4f px, %d false, "
      "%d ambiguous, %d/%d unmatched, %d/%d border and %d/%d contrast rejects\n",
      s.found, s.expected, s.rms(), s.false_readings, counters.matches.ambiguous,
      counters.matches.unmatched_left, counters.matches.unmatched_right,
      counters.left.rejected_border, counters.right.rejected_border,
      counters.left.rejected_contrast, counters.right.rejected_contrast);
  ASSERT_GT(s.expected, 100);
  EXPECT_GE(s.found, 0.99 * s.expected);
  EXPECT_LE(s.rms(), 0.2);
  EXPECT_EQ(s.false_readings, 0);
}

TEST(LandmarkExtraction, BareWallGivesNoLandmark) {
  const StereoScene scene = thesisStereoScene();
  const StereoCamera camera = testCamera();
  for (int frame = 0; frame < 5; ++frame) {
    // Facing the walls x = 0 and y = 0, which hold no disk, from several places.
    const Pose2 pose(1.0 + 0.5 * frame, 2.0 + 0.3 * frame, frame % 2 == 0 ? 3.14159 : -1.5708);
    const testing::RenderedPair pair = renderPair(scene, camera, pose, ImageEffects{}, 3, frame);
    const StereoExtraction out = extractStereoLandmarks(pair.left, pair.right, camera);
    EXPECT_TRUE(out.landmarks.empty()) << "frame " << frame;
    EXPECT_EQ(out.counters.left.accepted, 0) << "frame " << frame;
    EXPECT_EQ(out.counters.right.accepted, 0) << "frame " << frame;
  }
}

TEST(LandmarkExtraction, WallBetweenTwoNearCardsIsNoLandmark) {
  // Two disks 0.5 m apart on the wall x = 5, seen from 3 m: the wall between their cards is a
  // patch ~18 px wide, narrower than the background window, so the top-hat leaves it as bright
  // as a disk against the card grey the opening fills it with. (The thesis scene's disks at
  // (5, 4.9) and (3.2, 5) made one such false reading from (0, 4.3) facing x = 5.)
  StereoScene scene;
  scene.disks = {{1, {5.0, 2.25}, {-1.0, 0.0}}, {2, {5.0, 2.75}, {-1.0, 0.0}}};
  const StereoCamera camera = testCamera();
  const Pose2 pose(1.7, 2.5, 0.0);  // the head 3 m from the wall, between the two
  const testing::RenderedPair pair = renderPair(scene, camera, pose, ImageEffects{}, 4, 0);

  const StereoExtraction out = extractStereoLandmarks(pair.left, pair.right, camera);
  EXPECT_EQ(out.counters.left.accepted, 2);
  EXPECT_EQ(out.counters.right.accepted, 2);
  EXPECT_GE(out.counters.left.rejected_contrast, 1);
  EXPECT_GE(out.counters.right.rejected_contrast, 1);
  ASSERT_EQ(out.landmarks.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    // Readings come in order of u_left: the disk at y = 2.75 (to the left) first.
    const StereoPixels truth = *testing::diskCentreReading(scene.disks[1 - k], camera, pose);
    EXPECT_LT(squaredError(out.landmarks[k], truth), 1.0) << "reading " << k;
  }

  // The scene does hold the patch: without the surround test it is an accepted blob.
  ExtractionConfig no_surround_test;
  no_surround_test.min_island_contrast_grey = 0.0;
  BlobCounters left;
  extractLandmarkBlobs(pair.left, no_surround_test, &left);
  EXPECT_EQ(left.accepted, 3);
  EXPECT_EQ(left.rejected_contrast, 0);
}

TEST(LandmarkExtraction, TiltedNearDiskReadsAtItsCentreNotItsEllipsesCentre) {
  // A disk on the optical axis 1 m ahead, its wall turned 0.75 rad from the image plane either
  // way: the centre of its image ellipse lies 0.45 px off the image of the disk's centre,
  // towards the disk's nearer edge. The matcher moves the reading to the centre's image.
  StereoScene scene;
  scene.disks = {{1, {5.0, 2.5}, {-1.0, 0.0}}};
  const StereoCamera camera = testCamera();
  for (const double turn : {0.75, -0.75}) {
    const Eigen::Vector2d axis(std::cos(turn), std::sin(turn));
    const Eigen::Vector2d p_camera = scene.disks[0].p_world - 1.0 * axis;
    const Eigen::Vector2d p_platform = p_camera - 0.3 * axis;  // the head is 0.3 m ahead
    const Pose2 pose(p_platform.x(), p_platform.y(), turn);
    const std::optional<StereoPixels> truth =
        testing::fullyVisibleDisk(scene.disks[0], camera, pose, {.min_range_m = 0.9});
    ASSERT_TRUE(truth) << "turn " << turn;
    const testing::RenderedPair pair = renderPair(scene, camera, pose, ImageEffects{}, 8, 0);
    ExtractionConfig uncorrected;
    uncorrected.correct_perspective = false;
    const StereoExtraction raw = extractStereoLandmarks(pair.left, pair.right, camera, uncorrected);
    const StereoExtraction out = extractStereoLandmarks(pair.left, pair.right, camera);
    ASSERT_EQ(raw.landmarks.size(), 1u) << "turn " << turn;
    ASSERT_EQ(out.landmarks.size(), 1u) << "turn " << turn;
    std::printf("[ tilt     ] turn %+.2f: u_left error %+.3f px raw, %+.3f px corrected\n", turn,
                raw.landmarks[0].u_left - truth->u_left, out.landmarks[0].u_left - truth->u_left);
    // The bias is there ...
    EXPECT_GT(std::abs(raw.landmarks[0].u_left - truth->u_left), 0.3) << "turn " << turn;
    EXPECT_GT(std::abs(raw.landmarks[0].u_right - truth->u_right), 0.3) << "turn " << turn;
    // ... and gone.
    EXPECT_LT(std::sqrt(squaredError(out.landmarks[0], *truth)), 0.1) << "turn " << turn;
  }
}

TEST(LandmarkExtraction, DiskByTheCornerIsNotPulledTowardsTheOtherWall) {
  // Disk 3 sits 10 cm from the corner: its card is cut by the wall y = 5, 2.5 cm beyond the
  // disk's edge, so the wall y = 5 lies inside the centroid's margin on one side. Seen from
  // near the demo's start, 3.5 m away (with the ring's median as the centroid's background
  // level, these read 0.5-1.1 px off, towards the corner).
  const StereoScene scene = thesisStereoScene();
  const StereoCamera camera = testCamera();
  const LandmarkDisk& corner = scene.disks[2];
  ASSERT_DOUBLE_EQ(corner.p_world.y(), 4.9);
  for (int frame = 0; frame < 3; ++frame) {
    const Pose2 pose(2.0, 2.0 + 0.1 * frame, 0.7854);
    const std::optional<StereoPixels> truth = testing::fullyVisibleDisk(corner, camera, pose);
    ASSERT_TRUE(truth) << "frame " << frame;
    const testing::RenderedPair pair = renderPair(scene, camera, pose, ImageEffects{}, 6, frame);
    const StereoExtraction out = extractStereoLandmarks(pair.left, pair.right, camera);
    double best = 1e9;
    for (const StereoPixels& reading : out.landmarks) {
      best = std::min(best, std::sqrt(squaredError(reading, *truth)));
    }
    EXPECT_LT(best, 0.1) << "frame " << frame;
  }
}

TEST(LandmarkExtraction, PartlyVisibleDiskIsRejectedAndCounted) {
  const StereoScene scene = thesisStereoScene();
  const StereoCamera camera = testCamera();
  // From (3, 2.6), near disk 1 (5, 2.3), the head turned until the disk's centre sits on the left
  // image's left edge (found by bisection on the heading).
  double lo = 0.0, hi = -1.2;
  Pose2 pose;
  StereoPixels centre;
  for (int i = 0; i < 60; ++i) {
    const double heading = 0.5 * (lo + hi);
    pose = Pose2(3.0, 2.6, heading);
    centre = *projectMeasured(camera, testing::diskInCamera(scene.disks[0], camera, pose));
    (centre.u_left > 0.0 ? lo : hi) = heading;
  }
  ASSERT_LT(std::abs(centre.u_left), 0.5) << "the disk must straddle the border";
  const testing::RenderedPair pair = renderPair(scene, camera, pose, ImageEffects{}, 5, 0);
  BlobCounters left;
  const std::vector<LandmarkBlob> blobs = extractLandmarkBlobs(pair.left, {}, &left);
  EXPECT_GE(left.rejected_border, 1);
  for (const LandmarkBlob& b : blobs) {
    EXPECT_GT(std::abs(b.u_px - centre.u_left), 20.0) << "a cut disk must not be reported";
  }
}

TEST(LandmarkExtraction, LandmarkBehindTheCameraIsNotReported) {
  StereoScene scene = thesisStereoScene();
  const StereoCamera camera = testCamera();
  // A disk behind the head, facing it; the head looks at the bare wall x = 0.
  scene.disks.push_back({9, {4.0, 2.5}, {-1.0, 0.0}});
  const testing::RenderedPair pair =
      renderPair(scene, camera, Pose2(2.5, 2.5, 3.14159), ImageEffects{}, 9, 0);
  const StereoExtraction out = extractStereoLandmarks(pair.left, pair.right, camera);
  EXPECT_TRUE(out.landmarks.empty());
  // Bright wedges where the ceiling meets two walls may be components, never accepted blobs.
  EXPECT_EQ(out.counters.left.accepted, 0);
  EXPECT_EQ(out.counters.right.accepted, 0);
}

TEST(LandmarkExtraction, TwoCandidatesInTheBandAreAmbiguousNotGuessed) {
  // Two right blobs of the same size at the disparities a disk of this height allows.
  const StereoCamera camera = testCamera();
  const ExtractionConfig config;
  const double height_px = 13.5;  // a 15 cm disk at 3 m
  const double disparity_px = camera.intrinsics.baseline_m * height_px / 0.15;
  const LandmarkBlob left{330.0, 240.0, 140.0, height_px};
  const std::vector<LandmarkBlob> right{{330.0 - disparity_px, 240.0, 140.0, height_px},
                                        {330.0 - 1.2 * disparity_px, 241.0, 140.0, height_px}};
  MatchCounters counters;
  const std::vector<StereoPixels> pairs =
      matchStereoBlobs({left}, right, camera, config, &counters);
  EXPECT_TRUE(pairs.empty());
  EXPECT_EQ(counters.ambiguous, 1);
  EXPECT_EQ(counters.matched, 0);
  EXPECT_EQ(counters.unmatched_right, 0);
  // Without the second, it is matched.
  const std::vector<StereoPixels> one =
      matchStereoBlobs({left}, {right[0]}, camera, config, &counters);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(counters.matched, 1);
  EXPECT_EQ(counters.ambiguous, 0);
}

TEST(LandmarkExtraction, MatchingRespectsTheRowBandAndDisparitySign) {
  const StereoCamera camera = testCamera();
  const ExtractionConfig config;
  const LandmarkBlob left{330.0, 240.0, 140.0, 13.5};
  MatchCounters counters;
  // Outside the row band.
  EXPECT_TRUE(matchStereoBlobs({left}, {{319.2, 240.0 + camera.row_band_px + 0.5, 140.0, 13.5}},
                               camera, config, &counters)
                  .empty());
  EXPECT_EQ(counters.unmatched_left, 1);
  EXPECT_EQ(counters.unmatched_right, 1);
  // Negative disparity.
  EXPECT_TRUE(
      matchStereoBlobs({left}, {{340.8, 240.0, 140.0, 13.5}}, camera, config, &counters).empty());
  // A disparity far from the one the disk's size predicts (a disk 3 m away read at 0.5 m).
  EXPECT_TRUE(
      matchStereoBlobs({left}, {{265.0, 240.0, 140.0, 13.5}}, camera, config, &counters).empty());
  EXPECT_EQ(counters.unmatched_left, 1);
}

}  // namespace omniloc::vision
