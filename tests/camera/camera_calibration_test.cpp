// The extra camera calibration (thesis 5.6.1): the simulated pattern, camera_pattern.csv and
// the fit of each camera's quadratic.

#include "omniloc/calibration/camera_calibration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "omniloc/filters/chi_square.hpp"
#include "omniloc/io/camera_pattern_file.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/sim/camera_pattern.hpp"
#include "support/camera_fixtures.hpp"
#include "support/statistics.hpp"
#include "support/temp_path.hpp"

namespace omniloc {
namespace {

namespace fs = std::filesystem;

/// The thesis's measured image noise: 2.666e-3 px^2.
const double kNoiseStdPx = std::sqrt(2.666e-3);

void expectCoefficientsInTheirBand(const PixelCorrectionFit& fit, const PixelCorrection& truth) {
  const Eigen::Vector3d e(fit.correction.a2 - truth.a2, fit.correction.a1 - truth.a1,
                          fit.correction.a0 - truth.a0);
  // The coefficients' error against their covariance: chi-square with 3 dof.
  const double nees = e.dot(fit.coefficient_covariance.ldlt().solve(e));
  EXPECT_LT(nees, chiSquareQuantile(3, 0.999)) << e.transpose();
}

TEST(CameraCalibration, RecoversTheTrueCorrectionsFromTheSimulatedPattern) {
  const StereoCamera truth = testing::trueCamera();
  const int frames = 100;
  const CameraPatternRecording pattern =
      simulateCameraPattern(truth, defaultCameraPattern(), frames, kNoiseStdPx, 7);
  ASSERT_EQ(pattern.size(), 900u);
  const CameraCalibration c = calibrateCamera({pattern}, truth.intrinsics);
  EXPECT_EQ(c.markers, 9);
  EXPECT_EQ(c.min_frames, frames);
  expectCoefficientsInTheirBand(c.left, truth.left_correction);
  expectCoefficientsInTheirBand(c.right, truth.right_correction);
  // The corrected readings of every marker within 0.05 px of the pinhole model. Theory: each
  // residual is N(0, (1 - h) sigma^2 / frames); 18 of them stay within 4 sigma / sqrt(frames)
  // but once in 900 (Bonferroni).
  EXPECT_LE(c.max_residual_px, 0.05);
  EXPECT_LE(c.max_residual_px, 4.0 * kNoiseStdPx / std::sqrt(frames));
  // The image noise from the frame-to-frame scatter: pooled over 9 x 99 dof.
  for (const PixelCorrectionFit* fit : {&c.left, &c.right}) {
    const double dof = 9.0 * (frames - 1);
    const double V = kNoiseStdPx * kNoiseStdPx;
    EXPECT_GT(fit->pixel_variance_px2, V * testing::chiSquareQuantile(dof, -testing::kZ999) / dof);
    EXPECT_LT(fit->pixel_variance_px2, V * testing::chiSquareQuantile(dof, testing::kZ999) / dof);
    EXPECT_GE(fit->max_marker_variance_px2, fit->pixel_variance_px2);
  }
  // Depth: off by more than 10 % before, within 0.1 % after.
  EXPECT_GT(c.max_depth_error_raw, 0.10);
  EXPECT_LT(c.max_depth_error_corrected, 1e-3);
  std::printf(
      "[ measured ] camera calibration, %d frames: left [%.4g, %.5g, %.4g], right [%.4g, %.5g, "
      "%.4g]; max residual %.4f px (rms %.4f / %.4f); V %.3g / %.3g px^2; depth error %.1f %% "
      "before, %.3f %% after\n",
      frames, c.left.correction.a2, c.left.correction.a1, c.left.correction.a0,
      c.right.correction.a2, c.right.correction.a1, c.right.correction.a0, c.max_residual_px,
      c.left.rms_residual_px, c.right.rms_residual_px, c.left.pixel_variance_px2,
      c.right.pixel_variance_px2, 100.0 * c.max_depth_error_raw,
      100.0 * c.max_depth_error_corrected);
}

TEST(CameraCalibration, RecordingsAtTwoDistancesCombine) {
  const StereoCamera truth = testing::trueCamera();
  CameraPattern far = defaultCameraPattern();
  for (Eigen::Vector3d& p : far.markers_camera) {
    p.x() = 2.0;
  }
  const CameraCalibration c =
      calibrateCamera({simulateCameraPattern(truth, defaultCameraPattern(), 50, kNoiseStdPx, 1),
                       simulateCameraPattern(truth, far, 50, kNoiseStdPx, 2)},
                      truth.intrinsics);
  EXPECT_EQ(c.markers, 18);
  expectCoefficientsInTheirBand(c.left, truth.left_correction);
  expectCoefficientsInTheirBand(c.right, truth.right_correction);
}

void expectCalibrationRefused(const std::vector<CameraPatternRecording>& recordings,
                              const std::string& reason) {
  try {
    calibrateCamera(recordings, StereoIntrinsics{});
    ADD_FAILURE() << "accepted; expected: " << reason;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
  }
}

TEST(CameraCalibration, RefusesTooFewMarkersOrFrames) {
  const StereoCamera truth = testing::trueCamera();
  CameraPattern three;
  three.markers_camera = {{1.0, 0.5, 0.0}, {1.0, 0.0, 0.0}, {1.0, -0.5, 0.0}};
  expectCalibrationRefused({simulateCameraPattern(truth, three, 10, kNoiseStdPx, 1)},
                           "needs at least 4 markers, got 3");
  expectCalibrationRefused({}, "needs at least 4 markers, got 0");
  expectCalibrationRefused(
      {simulateCameraPattern(truth, defaultCameraPattern(), 1, kNoiseStdPx, 1)},
      "is read in 1 frame(s); needs at least 2");
  CameraPatternRecording moved =
      simulateCameraPattern(truth, defaultCameraPattern(), 3, kNoiseStdPx, 1);
  moved[12].p_camera.x() += 0.01;
  expectCalibrationRefused({moved}, "marker 3 of recording 1 moves between frames");
  CameraPatternRecording reversed =
      simulateCameraPattern(truth, defaultCameraPattern(), 3, kNoiseStdPx, 1);
  for (CameraPatternReading& r : reversed) {
    r.pixels.u_left = 640.0 - r.pixels.u_left;
  }
  expectCalibrationRefused({reversed}, "left camera's fitted map does not increase");
}

TEST(CameraPattern, DefaultPatternSpansTheImage) {
  const StereoCamera camera;
  const CameraPattern pattern = defaultCameraPattern();
  ASSERT_EQ(pattern.markers_camera.size(), 9u);
  double lowest = 640.0;
  double highest = 0.0;
  for (const Eigen::Vector3d& p : pattern.markers_camera) {
    const StereoPixels pixels = *projectPinhole(camera.intrinsics, p);
    lowest = std::min(lowest, pixels.u_right);
    highest = std::max(highest, pixels.u_left);
  }
  EXPECT_LT(lowest, 40.0);
  EXPECT_GT(highest, 600.0);
  // A marker outside an image is refused, not silently read.
  CameraPattern wide = pattern;
  wide.markers_camera.emplace_back(1.0, 1.5, 0.0);
  EXPECT_THROW(simulateCameraPattern(camera, wide, 1, 0.0, 1), std::invalid_argument);
}

TEST(CameraPattern, NoiseIsSeededAndWhite) {
  const StereoCamera camera;
  const CameraPatternRecording a = simulateCameraPattern(camera, defaultCameraPattern(), 4, 0.1, 9);
  const CameraPatternRecording b = simulateCameraPattern(camera, defaultCameraPattern(), 4, 0.1, 9);
  const CameraPatternRecording c =
      simulateCameraPattern(camera, defaultCameraPattern(), 4, 0.1, 10);
  EXPECT_EQ(a[5].pixels.u_left, b[5].pixels.u_left);
  EXPECT_NE(a[5].pixels.u_left, c[5].pixels.u_left);
  const StereoPixels ideal = *projectMeasured(camera, defaultCameraPattern().markers_camera[5]);
  EXPECT_NE(a[5].pixels.u_left, ideal.u_left);
  EXPECT_NEAR(a[5].pixels.u_left, ideal.u_left, 0.5);  // 5 sigma
}

fs::path scratch(const std::string& name) {
  const fs::path dir = omniloc::testing::tempPath("camera_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(CameraPatternFile, RoundTripsEveryDigit) {
  const CameraPatternRecording written =
      simulateCameraPattern(testing::trueCamera(), defaultCameraPattern(), 3, kNoiseStdPx, 4);
  const fs::path file = scratch("roundtrip") / io::kCameraPatternFile;
  io::writeCameraPattern(file.string(), written);
  const CameraPatternRecording read = io::readCameraPattern(file.string());
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t k = 0; k < read.size(); ++k) {
    EXPECT_EQ(read[k].frame, written[k].frame);
    EXPECT_EQ(read[k].marker, written[k].marker);
    EXPECT_EQ(read[k].p_camera, written[k].p_camera);
    EXPECT_EQ(read[k].pixels.u_left, written[k].pixels.u_left);
    EXPECT_EQ(read[k].pixels.v_left, written[k].pixels.v_left);
    EXPECT_EQ(read[k].pixels.u_right, written[k].pixels.u_right);
    EXPECT_EQ(read[k].pixels.v_right, written[k].pixels.v_right);
  }
}

/// The error reading a file of a header and the given rows: "FILE:LINE:COLUMN: field ...".
std::string readError(const std::string& rows) {
  const fs::path file = scratch("bad") / io::kCameraPatternFile;
  std::ofstream(file) << "frame,marker,x,y,z,u_left,v_left,u_right,v_right\n" << rows;
  try {
    io::readCameraPattern(file.string());
  } catch (const io::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(file.string(), 0), 0u) << what;  // names the file first
    return what.substr(file.string().size());
  }
  ADD_FAILURE() << "no error for:\n" << rows;
  return {};
}

TEST(CameraPatternFile, BadFilesNameLineColumnAndField) {
  const std::string good = "0,0,1,0.5,0,200,240,170,240\n";
  EXPECT_EQ(readError(good + "1.5,0,1,0.5,0,200,240,170,240\n").substr(0, 24),
            ":3:1: field 'frame': exp");
  EXPECT_EQ(readError(good + "1,-1,1,0.5,0,200,240,170,240\n").substr(0, 25),
            ":3:2: field 'marker': exp");
  EXPECT_EQ(readError(good + "1,0,1,0.5,0,nan,240,170,240\n").substr(0, 25),
            ":3:6: field 'u_left': a c");
  EXPECT_NE(
      readError(good + "1,0,1,0.6,0,200,240,170,240\n").find(":3:4: field 'y': marker 0 moved"),
      std::string::npos);
  EXPECT_NE(readError(good + "0,0,1,0.5,0,200,240,170,240\n")
                .find(":3:2: field 'marker': marker 0 "
                      "appears twice in frame 0"),
            std::string::npos);
  EXPECT_NE(readError(good + "1,0,1,0.5,0,200,240\n").find(":3:"), std::string::npos);
  EXPECT_NE(readError("").find("no readings"), std::string::npos);
  // A wrong header.
  const fs::path file = scratch("header") / io::kCameraPatternFile;
  std::ofstream(file) << "frame,marker,x,y,z,u_left,v_left,u_right\n0,0,1,0.5,0,200,240,170\n";
  EXPECT_THROW(io::readCameraPattern(file.string()), io::InputError);
  EXPECT_THROW(io::readCameraPattern((scratch("none") / "missing.csv").string()), io::InputError);
}

}  // namespace
}  // namespace omniloc
