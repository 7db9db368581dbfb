#pragma once
// Rendered stereo frames of a known scene for the vision tests, with the truth to score them.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "omniloc/camera/stereo_camera.hpp"
#include "omniloc/geometry/pose2.hpp"
#include "omniloc/sim/stereo_renderer.hpp"
#include "omniloc/sim/stereo_scene.hpp"

namespace omniloc::testing {

/// The true camera of the tests: the platform's head, 0.5 m above the floor.
inline StereoCamera testCamera() {
  StereoCamera camera;
  camera.height_m = 0.5;
  return camera;
}

struct RenderedPair {
  GreyImage left, right;
};

inline RenderedPair renderPair(const StereoScene& scene, const StereoCamera& camera,
                               const Pose2& T_world_platform, const ImageEffects& effects,
                               std::uint64_t seed, std::int64_t frame) {
  return {
      renderStereoView(scene, camera, T_world_platform, StereoSide::kLeft, effects, seed, frame),
      renderStereoView(scene, camera, T_world_platform, StereoSide::kRight, effects, seed, frame)};
}

/// The disk centre in the camera frame (3-D: x depth, y left, z up) [m].
inline Eigen::Vector3d diskInCamera(const LandmarkDisk& disk, const StereoCamera& camera,
                                    const Pose2& T_world_platform) {
  const Pose2 T_world_camera = T_world_platform * camera.T_platform_camera;
  const Eigen::Vector2d p = T_world_camera.inverse() * disk.p_world;
  return {p.x(), p.y(), 0.0};  // the centre is at the camera's height
}

/// Where the true camera reads the disk's centre, when the disk faces the camera; nullopt
/// otherwise.
inline std::optional<StereoPixels> diskCentreReading(const LandmarkDisk& disk,
                                                     const StereoCamera& camera,
                                                     const Pose2& T_world_platform) {
  const Pose2 T_world_camera = T_world_platform * camera.T_platform_camera;
  const Eigen::Vector2d to_camera = T_world_camera.translation() - disk.p_world;
  if (!(to_camera.dot(disk.normal_world) > 0.0)) {
    return std::nullopt;
  }
  return projectMeasured(camera, diskInCamera(disk, camera, T_world_platform));
}

/// The conditions under which a disk must be found.
struct Visibility {
  double min_range_m = 1.5;
  double max_range_m = 5.0;
  double max_incidence_rad = 1.0472;  ///< 60 deg off the disk's normal: a 2:1 ellipse
  double margin_px = 6.0;             ///< the whole disk this far inside both images
};

/// The disk's centre reading when the whole disk lies in both images under `visibility`;
/// nullopt otherwise.
inline std::optional<StereoPixels> fullyVisibleDisk(const LandmarkDisk& disk,
                                                    const StereoCamera& camera,
                                                    const Pose2& T_world_platform,
                                                    const Visibility& visibility = {}) {
  const Pose2 T_world_camera = T_world_platform * camera.T_platform_camera;
  const Eigen::Vector2d to_camera = T_world_camera.translation() - disk.p_world;
  const double range = to_camera.norm();
  if (range < visibility.min_range_m || range > visibility.max_range_m ||
      to_camera.dot(disk.normal_world) < range * std::cos(visibility.max_incidence_rad)) {
    return std::nullopt;
  }
  const Eigen::Vector2d tangent(-disk.normal_world.y(), disk.normal_world.x());
  const double m = visibility.margin_px;
  const auto inside = [&](double u, double v) {
    return u >= m && v >= m && u <= camera.intrinsics.width_px - 1 - m &&
           v <= camera.intrinsics.height_px - 1 - m;
  };
  for (int k = 0; k < 32; ++k) {
    const double a = 2.0 * 3.141592653589793 * k / 32.0;
    const Eigen::Vector2d p_world = disk.p_world + disk.radius_m * std::cos(a) * tangent;
    const Eigen::Vector2d p = T_world_camera.inverse() * p_world;
    const std::optional<StereoPixels> edge =
        projectMeasured(camera, {p.x(), p.y(), disk.radius_m * std::sin(a)});
    if (!edge || !inside(edge->u_left, edge->v_left) || !inside(edge->u_right, edge->v_right)) {
      return std::nullopt;
    }
  }
  return diskCentreReading(disk, camera, T_world_platform);
}

}  // namespace omniloc::testing
