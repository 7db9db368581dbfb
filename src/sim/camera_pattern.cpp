#include "omniloc/sim/camera_pattern.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "omniloc/sim/random_streams.hpp"

namespace omniloc {

CameraPattern defaultCameraPattern() {
  CameraPattern pattern;
  for (int k = 0; k < 9; ++k) {
    pattern.markers_camera.emplace_back(1.0, 1.0 - 0.25 * k, 0.0);
  }
  return pattern;
}

CameraPatternRecording simulateCameraPattern(const StereoCamera& true_camera,
                                             const CameraPattern& pattern, int frames,
                                             double pixel_noise_std_px, std::uint64_t seed) {
  std::vector<StereoPixels> ideal;
  for (std::size_t k = 0; k < pattern.markers_camera.size(); ++k) {
    const std::optional<StereoPixels> pixels =
        projectMeasured(true_camera, pattern.markers_camera[k]);
    if (!pixels || !insideImages(true_camera.intrinsics, *pixels)) {
      throw std::invalid_argument("camera pattern: marker " + std::to_string(k) +
                                  " is not inside both images");
    }
    ideal.push_back(*pixels);
  }
  RandomStream noise(seed, NoiseSource::kCameraPattern);
  const double variance = pixel_noise_std_px * pixel_noise_std_px;
  CameraPatternRecording out;
  out.reserve(static_cast<std::size_t>(std::max(frames, 0)) * ideal.size());
  for (int f = 0; f < frames; ++f) {
    for (std::size_t k = 0; k < ideal.size(); ++k) {
      CameraPatternReading r;
      r.frame = f;
      r.marker = static_cast<std::int64_t>(k);
      r.p_camera = pattern.markers_camera[k];
      r.pixels = ideal[k];
      r.pixels.u_left += noise.normal(variance);
      r.pixels.v_left += noise.normal(variance);
      r.pixels.u_right += noise.normal(variance);
      r.pixels.v_right += noise.normal(variance);
      out.push_back(r);
    }
  }
  return out;
}

StereoScene cameraPatternScene(const CameraPattern& pattern) {
  if (pattern.markers_camera.empty()) {
    throw std::invalid_argument("camera pattern scene: the pattern has no markers");
  }
  if (!(pattern.disk_radius_m > 0.0) || !(pattern.card_half_width_m > pattern.disk_radius_m)) {
    throw std::invalid_argument(
        "camera pattern scene: need 0 < disk radius < card half width, got " +
        std::to_string(pattern.disk_radius_m) + " and " +
        std::to_string(pattern.card_half_width_m) + " m");
  }
  StereoScene scene;
  double depth_m = 0.0;
  double reach_m = 0.0;
  for (std::size_t k = 0; k < pattern.markers_camera.size(); ++k) {
    const Eigen::Vector3d& p = pattern.markers_camera[k];
    if (!p.allFinite() || !(p.x() > 0.0) || p.z() != 0.0) {
      throw std::invalid_argument("camera pattern scene: marker " + std::to_string(k) +
                                  " must be finite, in front of the head (x > 0) and at the "
                                  "optical axis's height (z = 0)");
    }
    LandmarkDisk disk;
    disk.id = static_cast<std::int64_t>(k);
    disk.p_world = {p.x(), p.y()};
    disk.normal_world = {-1.0, 0.0};  // facing the head
    disk.radius_m = pattern.disk_radius_m;
    disk.card_half_width_m = pattern.card_half_width_m;
    scene.disks.push_back(disk);
    depth_m = std::max(depth_m, p.x());
    reach_m = std::max(reach_m, std::abs(p.y()) + pattern.card_half_width_m);
  }
  // The back wall at the farthest marker holds its card flat on it; the side walls lie far
  // enough out that the ~100 deg field of view meets the back wall first (2 x depth covers
  // up to 126 deg) and no corner crosses a marker.
  scene.room.x_min_m = -1.0;
  scene.room.x_max_m = depth_m;
  scene.room.y_max_m = std::max(reach_m, 2.0 * depth_m) + 0.5;
  scene.room.y_min_m = -scene.room.y_max_m;
  return scene;
}

Pose2 cameraPatternPlatformPose(const StereoCamera& camera) {
  return camera.T_platform_camera.inverse();
}

}  // namespace omniloc
