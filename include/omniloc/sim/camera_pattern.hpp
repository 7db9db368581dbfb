#pragma once
// The camera calibration pattern of thesis 5.6.1 and its simulated readings.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "omniloc/calibration/camera_calibration.hpp"
#include "omniloc/camera/stereo_camera.hpp"

namespace omniloc {

/// Markers at known positions in the camera frame (x depth, y left, z up) [m].
struct CameraPattern {
  std::vector<Eigen::Vector3d> markers_camera;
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

}  // namespace omniloc
