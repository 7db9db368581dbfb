#pragma once
// The camera calibration pattern of thesis 5.6.1 and its simulated readings.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "omniloc/camera/camera_pattern_reading.hpp"
#include "omniloc/camera/stereo_camera.hpp"
#include "omniloc/geometry/pose2.hpp"
#include "omniloc/sim/stereo_scene.hpp"

namespace omniloc {

/// Markers at known positions in the camera frame (x depth, y left, z up) [m].
struct CameraPattern {
  std::vector<Eigen::Vector3d> markers_camera;
  /// What each marker looks like: a white disk on a black square card, facing the head [m].
  /// The extractor's size test needs the disk's radius; the cards are narrower than the
  /// markers' spacing so that neighbours do not merge into one dark band.
  double disk_radius_m = 0.075;
  double card_half_width_m = 0.1;
};

/// The pattern this project uses (the thesis shows nine white markers on a black card at a
/// known distance, without the layout): nine markers in a horizontal row at the optical axis's
/// height (z = 0, where the landmarks are seen), 1.0 m in front of the head, from y = +1.0 m to
/// -1.0 m every 0.25 m. On the default head they fall between columns ~34 and ~606 of both
/// images, so the fit covers nearly the whole width the landmarks use.
CameraPattern defaultCameraPattern();

/// `frames` frames of the pattern read by `true_camera`: each marker through projectMeasured()
/// plus white noise of pixel_noise_std_px on each of the four readings, from the seed's
/// NoiseSource::kCameraPattern stream (frame by frame, marker by marker: u_left, v_left,
/// u_right, v_right). Throws std::invalid_argument when a marker is not inside both images.
CameraPatternRecording simulateCameraPattern(const StereoCamera& true_camera,
                                             const CameraPattern& pattern, int frames,
                                             double pixel_noise_std_px, std::uint64_t seed);

/// The calibration session as a scene for renderStereoView: the world frame is the head's
/// camera frame moved down to the floor (x depth, y left, heading 0), each marker a disk (id =
/// its index) on its card facing the head, on a wall at the farthest marker's depth, in a room
/// that reaches 1 m behind the head and beyond the image's sides, 2.5 m high (the head must
/// be lower: the renderer needs the camera inside the room). Throws std::invalid_argument
/// for a marker not in front of the head (x <= 0) or off the optical axis's height (z != 0:
/// the renderer centres every disk at the camera's height).
StereoScene cameraPatternScene(const CameraPattern& pattern);

/// The platform pose that puts `camera`'s head at the origin of cameraPatternScene's world,
/// facing +x: T_world_platform = T_platform_camera^-1.
Pose2 cameraPatternPlatformPose(const StereoCamera& camera);

}  // namespace omniloc
