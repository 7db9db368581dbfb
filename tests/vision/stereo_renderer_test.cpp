#include "omniloc/sim/stereo_renderer.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "vision/vision_fixtures.hpp"

namespace omniloc {

namespace {

using testing::testCamera;

/// Mean grey over a square of half-size r around (u, v).
double meanAround(const GreyImage& image, double u, double v, int r) {
  double sum = 0.0;
  int n = 0;
  for (int dv = -r; dv <= r; ++dv) {
    for (int du = -r; du <= r; ++du) {
      sum += image.at(static_cast<int>(std::lround(u)) + du, static_cast<int>(std::lround(v)) + dv);
      ++n;
    }
  }
  return sum / n;
}

ImageEffects noEffects() {
  ImageEffects e;
  e.lighting_gradient = 0.0;
  e.blur_sigma_px = 0.0;
  e.noise_std_grey = 0.0;
  return e;
}

}  // namespace

TEST(StereoRenderer, DiskAppearsWhereTheCameraProjectsItsCentre) {
  const StereoScene scene = thesisStereoScene();
  const StereoCamera camera = testCamera();
  const Pose2 T_world_platform(2.0, 3.5, 0.0);  // 3 m in front of disk 2 on the wall x = 5
  const ImageEffects effects = noEffects();
  const GreyImage left =
      renderStereoView(scene, camera, T_world_platform, StereoSide::kLeft, effects, 1, 0);
  const GreyImage right =
      renderStereoView(scene, camera, T_world_platform, StereoSide::kRight, effects, 1, 0);
  const StereoPixels centre =
      *projectMeasured(camera, testing::diskInCamera(scene.disks[1], camera, T_world_platform));
  EXPECT_NEAR(meanAround(left, centre.u_left, centre.v_left, 2), effects.disk_grey, 1e-9);
  EXPECT_NEAR(meanAround(right, centre.u_right, centre.v_right, 2), effects.disk_grey, 1e-9);
  // The card's black border 1.5 disk radii from the centre (7 px at 3 m), the wall beyond it.
  const double radius_px = camera.intrinsics.focalPx() * scene.disks[1].radius_m / 3.0;
  EXPECT_NEAR(
      left.at(static_cast<int>(centre.u_left), static_cast<int>(centre.v_left - 1.5 * radius_px)),
      effects.card_grey, 1e-9);
  EXPECT_NEAR(
      left.at(static_cast<int>(centre.u_left), static_cast<int>(centre.v_left - 3.0 * radius_px)),
      effects.wall_grey, 1e-9);
  // The floor below the horizon, the ceiling far above it.
  EXPECT_EQ(left.at(320, 470), effects.floor_grey);
  EXPECT_EQ(left.at(320, 5), effects.ceiling_grey);  // 2.6 m above the axis at 3 m
}

TEST(StereoRenderer, SameSeedAndFrameGiveTheSameImageOthersDiffer) {
  const StereoScene scene = thesisStereoScene();
  const StereoCamera camera = testCamera();
  const Pose2 pose(2.0, 3.0, 0.2);
  const ImageEffects effects;
  const GreyImage a = renderStereoView(scene, camera, pose, StereoSide::kLeft, effects, 7, 3);
  const GreyImage b = renderStereoView(scene, camera, pose, StereoSide::kLeft, effects, 7, 3);
  const GreyImage c = renderStereoView(scene, camera, pose, StereoSide::kLeft, effects, 7, 4);
  const GreyImage d = renderStereoView(scene, camera, pose, StereoSide::kLeft, effects, 8, 3);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_NE(a.pixels, c.pixels);
  EXPECT_NE(a.pixels, d.pixels);
}

TEST(StereoRenderer, LandmarkBehindTheCameraIsNotDrawn) {
  const StereoScene scene = thesisStereoScene();
  const StereoCamera camera = testCamera();
  // Facing the bare wall x = 0 with every disk behind: the image holds wall, floor and ceiling
  // greys only.
  const GreyImage image = renderStereoView(scene, camera, Pose2(3.0, 3.5, 3.14159),
                                           StereoSide::kLeft, noEffects(), 1, 0);
  const ImageEffects e = noEffects();
  for (std::uint8_t g : image.pixels) {
    // Edges mix floor, wall and ceiling; no card (20) or disk (235) grey anywhere.
    ASSERT_GE(g, e.floor_grey);
    ASSERT_LE(g, e.ceiling_grey);
  }
}

TEST(StereoRenderer, LightingFallsByAtMostTheGradient) {
  const StereoScene scene = thesisStereoScene();
  const StereoCamera camera = testCamera();
  ImageEffects e = noEffects();
  e.lighting_gradient = 0.3;
  e.floor_grey = e.wall_grey;
  e.ceiling_grey = e.wall_grey;
  const GreyImage image =
      renderStereoView(scene, camera, Pose2(3.0, 3.5, 3.14159), StereoSide::kLeft, e, 5, 2);
  const auto [lo, hi] = std::minmax_element(image.pixels.begin(), image.pixels.end());
  EXPECT_NEAR(*hi, e.wall_grey, 1.0);
  EXPECT_NEAR(*lo, e.wall_grey * 0.7, 1.0);
}

TEST(StereoRenderer, RejectsUnusableEffects) {
  ImageEffects e;
  e.supersampling = 0;
  EXPECT_THROW(
      renderStereoView(thesisStereoScene(), testCamera(), Pose2(), StereoSide::kLeft, e, 1, 0),
      std::invalid_argument);
}

}  // namespace omniloc
