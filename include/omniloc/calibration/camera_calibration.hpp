#pragma once
// The thesis's extra camera calibration (5.6.1): a pattern of markers at known positions in
// front of the head; per camera, a quadratic maps the pinhole pixel column to the one read,
// u = a2 u_p^2 + a1 u_p + a0, fitted by least squares. Its inverse corrects every raw reading.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "omniloc/camera/camera_pattern_reading.hpp"
#include "omniloc/camera/stereo_camera.hpp"

namespace omniloc {

/// One camera's fitted correction.
struct PixelCorrectionFit {
  PixelCorrection correction;
  /// Covariance of (a2, a1, a0) from the frame-to-frame scatter of the readings (the markers'
  /// means carry pixel_variance / frames each) [1/px^2, 1/px, 1; ...].
  Eigen::Matrix3d coefficient_covariance = Eigen::Matrix3d::Zero();
  /// The frame-to-frame variance of one reading, pooled over the markers [px^2]: the image
  /// noise (the thesis measured 2.666e-3 px^2 at most; it used 1 px^2 in (5.4) to cover the
  /// systematic error the quadratic leaves).
  double pixel_variance_px2 = 0.0;
  double max_marker_variance_px2 = 0.0;  ///< the largest marker's (the thesis's figure)
  /// The largest |corrected - pinhole| over the markers: the correction's inverse applied to
  /// each marker's mean reading against its pinhole column [px].
  double max_residual_px = 0.0;
  double rms_residual_px = 0.0;
};

struct CameraCalibration {
  PixelCorrectionFit left;
  PixelCorrectionFit right;
  int markers = 0;     ///< distinct markers over all recordings
  int min_frames = 0;  ///< the fewest frames any marker was read in
  int readings = 0;
  double max_residual_px = 0.0;  ///< of both cameras
  /// The largest relative depth error of a marker triangulated from its mean readings, before
  /// (no correction) and after the fitted correction (the thesis: up to 15 % before).
  double max_depth_error_raw = 0.0;
  double max_depth_error_corrected = 0.0;
};

struct CameraCalibrationOptions {
  /// A quadratic needs 3 distinct columns; one more leaves a residual to check it by.
  int min_markers = 4;
  int min_frames = 2;  ///< per marker, for the frame-to-frame variance
};

/// Fits both cameras' corrections from one or more recordings of the pattern, with the head's
/// nominal `intrinsics` giving each marker's pinhole column. Markers are told apart by their
/// recording and id. Throws std::invalid_argument, saying why, for too few markers or frames,
/// a marker whose position differs between frames, a non-finite value, or a fit that does not
/// increase over the image.
CameraCalibration calibrateCamera(const std::vector<CameraPatternRecording>& recordings,
                                  const StereoIntrinsics& intrinsics,
                                  const CameraCalibrationOptions& options = {});

}  // namespace omniloc
