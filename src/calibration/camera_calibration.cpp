#include "omniloc/calibration/camera_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace omniloc {

namespace {

[[noreturn]] void fail(const std::string& why) {
  throw std::invalid_argument("camera calibration: " + why);
}

/// Running mean and sum of squared deviations (Welford), stable over many frames.
struct Scatter {
  int n = 0;
  double mean = 0.0;
  double m2 = 0.0;
  void add(double value) {
    ++n;
    const double delta = value - mean;
    mean += delta / n;
    m2 += delta * (value - mean);
  }
  double variance() const { return n > 1 ? m2 / (n - 1) : 0.0; }
};

struct Marker {
  Eigen::Vector3d p_camera = Eigen::Vector3d::Zero();
  Scatter left;
  Scatter right;
  double u_pinhole_left = 0.0;
  double u_pinhole_right = 0.0;
};

using MarkerKey = std::pair<std::size_t, std::int64_t>;  // (recording, marker id)

std::string name(const MarkerKey& key) {
  return "marker " + std::to_string(key.second) + " of recording " + std::to_string(key.first + 1);
}

void addReading(const CameraPatternReading& r, const MarkerKey& key,
                std::map<MarkerKey, Marker>& markers) {
  if (!r.p_camera.allFinite() || !std::isfinite(r.pixels.u_left) ||
      !std::isfinite(r.pixels.u_right)) {
    fail(name(key) + ", frame " + std::to_string(r.frame) + ": non-finite value");
  }
  auto [it, inserted] = markers.try_emplace(key);
  Marker& m = it->second;
  if (inserted) {
    m.p_camera = r.p_camera;
  } else if ((m.p_camera - r.p_camera).norm() > 1e-9) {
    fail(name(key) + " moves between frames (frame " + std::to_string(r.frame) + ")");
  }
  m.left.add(r.pixels.u_left);
  m.right.add(r.pixels.u_right);
}

std::map<MarkerKey, Marker> collect(const std::vector<CameraPatternRecording>& recordings,
                                    const StereoIntrinsics& intrinsics) {
  std::map<MarkerKey, Marker> markers;
  for (std::size_t k = 0; k < recordings.size(); ++k) {
    for (const CameraPatternReading& r : recordings[k]) {
      addReading(r, {k, r.marker}, markers);
    }
  }
  for (auto& [key, m] : markers) {
    const std::optional<StereoPixels> pinhole = projectPinhole(intrinsics, m.p_camera);
    if (!pinhole) {
      fail(name(key) + " is not in front of the camera (x must be > 0)");
    }
    m.u_pinhole_left = pinhole->u_left;
    m.u_pinhole_right = pinhole->u_right;
  }
  return markers;
}

struct Column {
  double u_pinhole = 0.0;
  const Scatter* reading = nullptr;
};

/// Least squares of the mean reading on the pinhole column. The design's columns are scaled
/// by the image width so that u^2 ~ 4e5 does not dominate the conditioning.
PixelCorrectionFit fitCorrection(const std::vector<Column>& columns, double width_px) {
  const auto n = static_cast<Eigen::Index>(columns.size());
  Eigen::MatrixXd X(n, 3);
  Eigen::VectorXd y(n);
  Eigen::VectorXd mean_variance(n);
  PixelCorrectionFit fit;
  double pooled_m2 = 0.0;
  int pooled_dof = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Column& c = columns[static_cast<std::size_t>(i)];
    const double s = c.u_pinhole / width_px;
    X.row(i) << s * s, s, 1.0;
    y(i) = c.reading->mean;
    pooled_m2 += c.reading->m2;
    pooled_dof += c.reading->n - 1;
    fit.max_marker_variance_px2 = std::max(fit.max_marker_variance_px2, c.reading->variance());
  }
  fit.pixel_variance_px2 = pooled_m2 / pooled_dof;
  for (Eigen::Index i = 0; i < n; ++i) {
    mean_variance(i) = fit.pixel_variance_px2 / columns[static_cast<std::size_t>(i)].reading->n;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  if (qr.rank() < 3) {
    fail("the markers give fewer than 3 distinct pinhole columns; a quadratic is not determined");
  }
  const Eigen::Vector3d c = qr.solve(y);
  const Eigen::Vector3d unscale(1.0 / (width_px * width_px), 1.0 / width_px, 1.0);
  fit.correction = {c(0) * unscale(0), c(1) * unscale(1), c(2)};
  // Covariance of the scaled coefficients, (X^T X)^-1 X^T D X (X^T X)^-1, then unscaled.
  const Eigen::Matrix3d XtX_inv = (X.transpose() * X).ldlt().solve(Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d middle = X.transpose() * mean_variance.asDiagonal() * X;
  fit.coefficient_covariance =
      unscale.asDiagonal() * (XtX_inv * middle * XtX_inv) * unscale.asDiagonal();
  return fit;
}

void requireIncreasing(const PixelCorrection& c, double width_px, const char* camera) {
  if (!(c.slope(0.0) > 0.0 && c.slope(width_px) > 0.0)) {
    fail(std::string("the ") + camera +
         " camera's fitted map does not increase over the image (the markers' readings are "
         "out of order)");
  }
}

/// The inverse of the fit applied to each marker's mean reading against its pinhole column.
void residuals(PixelCorrectionFit& fit, const std::vector<Column>& columns) {
  double sum2 = 0.0;
  for (const Column& c : columns) {
    const double r = fit.correction.pinhole(c.reading->mean) - c.u_pinhole;
    fit.max_residual_px = std::max(fit.max_residual_px, std::abs(r));
    sum2 += r * r;
  }
  fit.rms_residual_px = std::sqrt(sum2 / static_cast<double>(columns.size()));
}

double relativeDepthError(const StereoIntrinsics& intrinsics, double u_left, double u_right,
                          double depth_m) {
  if (!(u_left - u_right > 0.0)) {
    return INFINITY;  // no disparity: the point is at infinity
  }
  return std::abs(triangulatePinhole(intrinsics, u_left, u_right).x() - depth_m) / depth_m;
}

}  // namespace

CameraCalibration calibrateCamera(const std::vector<CameraPatternRecording>& recordings,
                                  const StereoIntrinsics& intrinsics,
                                  const CameraCalibrationOptions& options) {
  const std::map<MarkerKey, Marker> markers = collect(recordings, intrinsics);
  CameraCalibration out;
  out.markers = static_cast<int>(markers.size());
  if (out.markers < options.min_markers) {
    fail("needs at least " + std::to_string(options.min_markers) + " markers, got " +
         std::to_string(out.markers));
  }
  std::vector<Column> left;
  std::vector<Column> right;
  const int min_frames = std::max(options.min_frames, 2);  // a variance needs two
  out.min_frames = markers.begin()->second.left.n;
  for (const auto& [key, m] : markers) {
    if (m.left.n < min_frames) {
      fail(name(key) + " is read in " + std::to_string(m.left.n) + " frame(s); needs at least " +
           std::to_string(min_frames) + " for the image noise");
    }
    out.min_frames = std::min(out.min_frames, m.left.n);
    out.readings += m.left.n;
    left.push_back({m.u_pinhole_left, &m.left});
    right.push_back({m.u_pinhole_right, &m.right});
  }
  const double width = intrinsics.width_px;
  out.left = fitCorrection(left, width);
  out.right = fitCorrection(right, width);
  requireIncreasing(out.left.correction, width, "left");
  requireIncreasing(out.right.correction, width, "right");
  residuals(out.left, left);
  residuals(out.right, right);
  out.max_residual_px = std::max(out.left.max_residual_px, out.right.max_residual_px);
  for (const auto& [key, m] : markers) {
    out.max_depth_error_raw =
        std::max(out.max_depth_error_raw,
                 relativeDepthError(intrinsics, m.left.mean, m.right.mean, m.p_camera.x()));
    out.max_depth_error_corrected =
        std::max(out.max_depth_error_corrected,
                 relativeDepthError(intrinsics, out.left.correction.pinhole(m.left.mean),
                                    out.right.correction.pinhole(m.right.mean), m.p_camera.x()));
  }
  return out;
}

}  // namespace omniloc
