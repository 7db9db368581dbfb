#pragma once
// The thesis's stereo head (Chapter 5): a rectified pinhole pair in the plane, its pixel
// correction (5.6.1), projection (5.1)-(5.2), triangulation (5.3) and its covariance (5.4).
//
// Frames. The camera frame "camera" has its origin midway between the two optical centres, x
// along the optical axis (depth) and y to the left, z up, like the platform's. The thesis
// writes a point as (Cx, Cy) with Cx to the right and Cy the depth: Cx = -y_camera,
// Cy = x_camera. Pixels: u to the right from the image's left edge, v down from its top edge.

#include <Eigen/Core>
#include <optional>

#include "omniloc/geometry/pose2.hpp"

namespace omniloc {

/// One camera's map from the pinhole pixel column to the one it reads, u = a2 u_p^2 + a1 u_p +
/// a0 [px] (thesis 5.6.1, fitted per camera), and its inverse that corrects every raw pixel.
/// The default is the thesis's example.
struct PixelCorrection {
  double a2 = 3.6e-5;  ///< [1/px]
  double a1 = 0.98;
  double a0 = 3.1;  ///< [px]

  /// The column the camera reads for a pinhole column u_pinhole_px.
  double measured(double u_pinhole_px) const;
  /// The pinhole column whose reading is u_measured_px (the root of the quadratic nearest the
  /// linear solution; stable when a2 -> 0).
  double pinhole(double u_measured_px) const;
  /// d measured / d pinhole at u_pinhole_px [px/px].
  double slope(double u_pinhole_px) const { return 2.0 * a2 * u_pinhole_px + a1; }
  /// The identity map (a camera that needs no correction).
  static PixelCorrection identity() { return {0.0, 1.0, 0.0}; }
};

/// The stereo head's geometry. Defaults: the thesis's Point Grey head (two 640 x 480 CCDs of
/// 7.4 um pixels, f = 2 mm, 12 cm baseline: a field of view of about 100 deg).
struct StereoIntrinsics {
  int width_px = 640;
  int height_px = 480;
  double pixel_size_m = 7.4e-6;  ///< dx = dy
  double focal_length_m = 2.0e-3;
  double baseline_m = 0.12;  ///< 2 b
  double u0_px = 320.0;      ///< C_x0: the principal point's column
  double v0_px = 240.0;      ///< its row

  double focalPx() const { return focal_length_m / pixel_size_m; }
  double halfBaseline() const { return 0.5 * baseline_m; }
  /// The horizontal field of view [rad].
  double fieldOfView() const;
};

/// The stereo sensor as the estimator sees it.
struct StereoCamera {
  StereoIntrinsics intrinsics;
  /// The camera frame's pose on the platform [m, m, rad].
  Pose2 T_platform_camera;
  /// Height of the optical axis above the floor [m]; the landmarks' centres are assumed at the
  /// same height (the thesis's set-up), which is what makes the plane model hold.
  double height_m = 0.5;
  PixelCorrection left_correction;
  PixelCorrection right_correction;
  /// Variance of one raw pixel column reading [px^2], V_l and V_r of (5.4). The thesis measured
  /// 2.666e-3 px^2 of image noise and used 1 px^2 to cover residual systematic error.
  double pixel_variance_left_px2 = 1.0;
  double pixel_variance_right_px2 = 1.0;
  /// A frame stamped t (its arrival) was exposed at t - delay_s [s].
  double delay_s = 0.0;
  /// Readings with a disparity below this are not triangulated (too far to be of use) [px].
  double min_disparity_px = 2.0;
  /// Readings farther than this from the camera are not used [m].
  double max_range_m = 8.0;
  /// Left and right readings of one landmark lie within this many rows of each other (the
  /// rectified pair; the matcher's band) [px].
  double row_band_px = 4.0;
  /// Gate on a sighting's NIS (chi-square, 2 dof) at this probability; Huber weighting beyond
  /// NIS = 2 huber_k^2 (as RangeBearingSensor).
  double gate_probability = 0.9999;
  double huber_k = 2.0;
};

/// Throws std::invalid_argument naming the field when a parameter is unusable.
void validate(const StereoCamera& camera);

/// A landmark's readings in one stereo pair [px].
struct StereoPixels {
  double u_left = 0.0;
  double v_left = 0.0;
  double u_right = 0.0;
  double v_right = 0.0;
  double disparity() const { return u_left - u_right; }
};

/// Pinhole projection (5.1)-(5.2) of p_camera (3-D: x depth, y left, z up, relative to the
/// optical centres' midpoint) [px]. nullopt when the point is not in front of both cameras.
std::optional<StereoPixels> projectPinhole(const StereoIntrinsics& intrinsics,
                                           const Eigen::Vector3d& p_camera);

/// What the camera reads: the pinhole projection through each camera's PixelCorrection.
std::optional<StereoPixels> projectMeasured(const StereoCamera& camera,
                                            const Eigen::Vector3d& p_camera);

/// Whether readings lie inside both images.
bool insideImages(const StereoIntrinsics& intrinsics, const StereoPixels& pixels);

/// A triangulated point in the camera's plane and its covariance (5.4) [m, m^2].
struct TriangulatedPoint {
  Eigen::Vector2d p_camera = Eigen::Vector2d::Zero();
  Eigen::Matrix2d C_camera = Eigen::Matrix2d::Zero();
};

/// Triangulation (5.3) of pinhole columns u_left_px, u_right_px [px] into the plane, with the
/// Jacobian of (x, y)_camera with respect to (u_left_px, u_right_px) if asked. The disparity
/// must be positive.
Eigen::Vector2d triangulatePinhole(const StereoIntrinsics& intrinsics, double u_left_px,
                                   double u_right_px, Eigen::Matrix2d* J_p_u = nullptr);

/// Raw readings -> corrected pinhole columns -> triangulated point, with
/// C = J diag(V_l / s_l^2, V_r / s_r^2) J^T (5.4), s the correction's slope at the reading.
/// nullopt when the corrected disparity is below min_disparity_px or the point is beyond
/// max_range_m.
std::optional<TriangulatedPoint> triangulate(const StereoCamera& camera,
                                             const StereoPixels& raw_pixels);

/// The same point and covariance in the platform frame [m, m^2].
struct PlatformPoint {
  Eigen::Vector2d p_platform = Eigen::Vector2d::Zero();
  Eigen::Matrix2d C_platform = Eigen::Matrix2d::Zero();
};
PlatformPoint toPlatform(const StereoCamera& camera, const TriangulatedPoint& in_camera);

}  // namespace omniloc
