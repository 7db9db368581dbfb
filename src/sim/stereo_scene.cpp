#include "omniloc/sim/stereo_scene.hpp"

namespace omniloc {

StereoScene thesisStereoScene() {
  StereoScene scene;
  const Eigen::Vector2d into_room_from_east{-1.0, 0.0};   // the wall x = x_max
  const Eigen::Vector2d into_room_from_north{0.0, -1.0};  // the wall y = y_max
  const double east = scene.room.x_max_m;
  const double north = scene.room.y_max_m;
  // Seen from the demo's start (2, 2) facing the corner they lie 2.5-4 m away, up to 42 deg
  // either side of the optical axis. One sits near the corner, so that no circle through the
  // landmarks passes near the camera (on that "danger circle" of resection the bearings cannot
  // tell a sideways shift from a turn: with the five spaced evenly along the two walls, the
  // frame's pose std doubled).
  scene.disks = {
      {1, {east, 2.3}, into_room_from_east},  {2, {east, 3.2}, into_room_from_east},
      {3, {east, 4.9}, into_room_from_east},  {4, {3.2, north}, into_room_from_north},
      {5, {2.3, north}, into_room_from_north},
  };
  return scene;
}

StereoTruth defaultStereoTruth() {
  StereoTruth truth;
  truth.camera.T_platform_camera = Pose2(0.3, 0.0, 0.0);
  truth.camera.height_m = 0.5;
  truth.camera.delay_s = 0.1;
  truth.camera.pixel_variance_left_px2 = truth.pixel_noise_std_px * truth.pixel_noise_std_px;
  truth.camera.pixel_variance_right_px2 = truth.camera.pixel_variance_left_px2;
  truth.landmark_survey_std_m = 0.001;
  return truth;
}

}  // namespace omniloc
