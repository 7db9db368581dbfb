#pragma once
// camera_pattern.csv: the readings of the camera calibration pattern (thesis 5.6.1), input of
// `omniloc calibrate camera`.

#include <string>

#include "omniloc/calibration/camera_calibration.hpp"

namespace omniloc::io {

/// The file a run directory holds the pattern in.
inline constexpr const char* kCameraPatternFile = "camera_pattern.csv";

/// `frame,marker,x,y,z,u_left,v_left,u_right,v_right`: one row per frame and marker; x, y, z the
/// marker's known position in the camera frame (x depth, y left, z up) [m], then the raw pixel
/// readings [px]. frame and marker are integers >= 0, a (frame, marker) pair appears once, a
/// marker keeps its position in every frame, and every value is finite: an InputError names the
/// file, line, column and field otherwise. Calibration data has no place for a NaN.
CameraPatternRecording readCameraPattern(const std::string& path);
void writeCameraPattern(const std::string& path, const CameraPatternRecording& readings);

}  // namespace omniloc::io
