#include "omniloc/camera/stereo_camera.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace omniloc {

double PixelCorrection::measured(double u_pinhole_px) const {
  return (a2 * u_pinhole_px + a1) * u_pinhole_px + a0;
}

double PixelCorrection::pinhole(double u_measured_px) const {
  // a2 u^2 + a1 u + (a0 - m) = 0. The root near the linear solution, written so that it does
  // not cancel when a2 is small: u = 2 c / (-a1 - sqrt(a1^2 - 4 a2 c)) with c = a0 - m.
  const double c = a0 - u_measured_px;
  const double discriminant = a1 * a1 - 4.0 * a2 * c;
  if (discriminant < 0.0) {
    return -a1 / (2.0 * a2);  // beyond the map's turning point: its nearest valid column
  }
  const double q = -0.5 * (a1 + std::copysign(std::sqrt(discriminant), a1));
  return c / q;
}

double StereoIntrinsics::fieldOfView() const {
  const double f = focalPx();
  return std::atan(u0_px / f) + std::atan((width_px - u0_px) / f);
}

namespace {

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) {
    throw std::invalid_argument("stereo camera: " + field + " " + why);
  }
}

void validateCorrection(const PixelCorrection& c, int width_px, const std::string& name) {
  require(std::isfinite(c.a2) && std::isfinite(c.a1) && std::isfinite(c.a0), name,
          "must be finite");
  // The map must be increasing over the image, or the correction is not unique.
  require(c.slope(0.0) > 0.0 && c.slope(width_px) > 0.0, name,
          "must increase over the image (a1 + 2 a2 u > 0 for u in [0, width])");
}

}  // namespace

void validate(const StereoCamera& camera) {
  const StereoIntrinsics& in = camera.intrinsics;
  require(in.width_px > 0 && in.height_px > 0, "image size", "must be positive");
  require(std::isfinite(in.pixel_size_m) && in.pixel_size_m > 0.0, "pixel_size", "must be > 0");
  require(std::isfinite(in.focal_length_m) && in.focal_length_m > 0.0, "focal_length",
          "must be > 0");
  require(std::isfinite(in.baseline_m) && in.baseline_m > 0.0, "baseline", "must be > 0");
  require(std::isfinite(in.u0_px) && std::isfinite(in.v0_px), "principal point", "must be finite");
  validateCorrection(camera.left_correction, in.width_px, "left correction");
  validateCorrection(camera.right_correction, in.width_px, "right correction");
  require(std::isfinite(camera.pixel_variance_left_px2) && camera.pixel_variance_left_px2 > 0.0,
          "pixel_variance (left)", "must be > 0");
  require(std::isfinite(camera.pixel_variance_right_px2) && camera.pixel_variance_right_px2 > 0.0,
          "pixel_variance (right)", "must be > 0");
  require(std::isfinite(camera.delay_s) && camera.delay_s >= 0.0, "delay", "must be >= 0");
  require(std::isfinite(camera.min_disparity_px) && camera.min_disparity_px > 0.0,
          "min_disparity", "must be > 0");
  require(camera.max_range_m > 0.0, "max_range", "must be > 0");
  require(camera.row_band_px > 0.0, "row_band", "must be > 0");
  require(camera.gate_probability > 0.0 && camera.gate_probability <= 1.0, "gate_probability",
          "must be in (0, 1]");
  require(camera.huber_k > 0.0, "huber_k", "must be > 0");
}

std::optional<StereoPixels> projectPinhole(const StereoIntrinsics& intrinsics,
                                           const Eigen::Vector3d& p_camera) {
  const double depth = p_camera.x();
  if (!(depth > 0.0)) {
    return std::nullopt;
  }
  const double f = intrinsics.focalPx();
  const double b = intrinsics.halfBaseline();
  const double lateral = -p_camera.y();  // the thesis's Cx, to the right
  StereoPixels pixels;
  pixels.u_left = f * (lateral + b) / depth + intrinsics.u0_px;
  pixels.u_right = f * (lateral - b) / depth + intrinsics.u0_px;
  pixels.v_left = intrinsics.v0_px - f * p_camera.z() / depth;
  pixels.v_right = pixels.v_left;
  return pixels;
}

std::optional<StereoPixels> projectMeasured(const StereoCamera& camera,
                                            const Eigen::Vector3d& p_camera) {
  std::optional<StereoPixels> pixels = projectPinhole(camera.intrinsics, p_camera);
  if (pixels) {
    pixels->u_left = camera.left_correction.measured(pixels->u_left);
    pixels->u_right = camera.right_correction.measured(pixels->u_right);
  }
  return pixels;
}

bool insideImages(const StereoIntrinsics& intrinsics, const StereoPixels& pixels) {
  const auto inside = [&](double u, double v) {
    return u >= 0.0 && u <= intrinsics.width_px && v >= 0.0 && v <= intrinsics.height_px;
  };
  return inside(pixels.u_left, pixels.v_left) && inside(pixels.u_right, pixels.v_right);
}

Eigen::Vector2d triangulatePinhole(const StereoIntrinsics& intrinsics, double u_left_px,
                                   double u_right_px, Eigen::Matrix2d* J_p_u) {
  // (5.3) in pixels: with ul, ur the columns relative to the principal point and d = ul - ur,
  // Cx = b (ul + ur) / d, Cy = 2 b f / d.
  const double f = intrinsics.focalPx();
  const double b = intrinsics.halfBaseline();
  const double ul = u_left_px - intrinsics.u0_px;
  const double ur = u_right_px - intrinsics.u0_px;
  const double d = ul - ur;
  const double lateral = b * (ul + ur) / d;
  const double depth = 2.0 * b * f / d;
  if (J_p_u != nullptr) {
    // dCx/dul = -2 b ur / d^2, dCx/dur = 2 b ul / d^2; dCy/dul = -2 b f / d^2 = -dCy/dur.
    const double k = 2.0 * b / (d * d);
    const double dlat_dul = -k * ur;
    const double dlat_dur = k * ul;
    const double ddepth_dul = -k * f;
    // Camera frame: x = Cy, y = -Cx.
    *J_p_u << ddepth_dul, -ddepth_dul, -dlat_dul, -dlat_dur;
  }
  return {depth, -lateral};
}

std::optional<TriangulatedPoint> triangulate(const StereoCamera& camera,
                                             const StereoPixels& raw_pixels) {
  const double ul = camera.left_correction.pinhole(raw_pixels.u_left);
  const double ur = camera.right_correction.pinhole(raw_pixels.u_right);
  if (!(ul - ur >= camera.min_disparity_px)) {
    return std::nullopt;
  }
  Eigen::Matrix2d J;
  TriangulatedPoint point;
  point.p_camera = triangulatePinhole(camera.intrinsics, ul, ur, &J);
  if (!(point.p_camera.norm() <= camera.max_range_m)) {
    return std::nullopt;
  }
  // A raw reading's variance V becomes V / s^2 on the corrected column (s = d raw / d pinhole).
  const double sl = camera.left_correction.slope(ul);
  const double sr = camera.right_correction.slope(ur);
  const Eigen::Vector2d V(camera.pixel_variance_left_px2 / (sl * sl),
                          camera.pixel_variance_right_px2 / (sr * sr));
  point.C_camera = J * V.asDiagonal() * J.transpose();
  point.C_camera = 0.5 * (point.C_camera + point.C_camera.transpose()).eval();
  return point;
}

PlatformPoint toPlatform(const StereoCamera& camera, const TriangulatedPoint& in_camera) {
  const Eigen::Matrix2d R = camera.T_platform_camera.rotation().matrix();
  PlatformPoint out;
  out.p_platform = camera.T_platform_camera * in_camera.p_camera;
  out.C_platform = R * in_camera.C_camera * R.transpose();
  return out;
}

}  // namespace omniloc
