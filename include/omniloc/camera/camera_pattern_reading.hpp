#pragma once
// A reading of the camera calibration pattern (thesis 5.6.1): one marker in one frame, a row of
// camera_pattern.csv. The simulator writes them, the calibration fits them.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "omniloc/camera/stereo_camera.hpp"

namespace omniloc {

/// One marker's readings in one frame of the pattern (a row of camera_pattern.csv).
struct CameraPatternReading {
  std::int64_t frame = 0;
  std::int64_t marker = 0;
  /// The marker's known position in the camera frame (x depth, y left, z up) [m].
  Eigen::Vector3d p_camera = Eigen::Vector3d::Zero();
  StereoPixels pixels;  ///< raw readings [px]
};

/// A pattern recorded once: every frame of one set-up (the markers fixed, the head still).
using CameraPatternRecording = std::vector<CameraPatternReading>;

}  // namespace omniloc
