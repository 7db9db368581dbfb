// `omniloc calibrate camera` from the rendered images of the pattern (thesis 5.6.1): the
// simulated calibration session's frames, their extraction and assignment to the markers, and
// the fit against the true lens maps and against the fit from the pixel readings.

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "apps/cli_json.hpp"
#include "apps/cli_support.hpp"
#include "omniloc/io/camera_pattern_file.hpp"
#include "omniloc/sim/camera_pattern.hpp"
#include "omniloc/sim/stereo_renderer.hpp"
#include "omniloc/vision/pattern_extraction.hpp"
#include "support/camera_fixtures.hpp"

namespace omniloc {
namespace {

namespace fs = std::filesystem;

using test::jsonNumber;
using test::jsonString;

std::string setLensMaps() {
  return " --set 'stereo.camera.left_correction=[2.0e-5, 0.985, 4.0]'"
         " --set 'stereo.camera.right_correction=[5.0e-5, 0.97, -1.0]'";
}

/// One simulated run with images of that head, shared by the tests of one process (each works
/// on a copy). ctest runs every test in a process of its own, two at a time: the folder is the
/// process's, and removed when it ends. A short straight run: the calibration session's frames
/// do not depend on the scenario, and the stereo demo's 162 run pairs would only add ~6 s of
/// rendering.
const fs::path& simulatedRun() {
  struct Run {
    fs::path folder = test::scratchFolder("camera_images_run_" + std::to_string(getpid()));
    ~Run() {
      std::error_code ignored;
      fs::remove_all(folder, ignored);
    }
  };
  static const Run run;
  static const fs::path dir = [] {
    const test::CliResult r = test::runCli(
        "simulate --scenario straight --length 0.3 --sensors odometry,stereo,images --seed 5" +
        setLensMaps() + " --out " + (run.folder / "run").string());
    EXPECT_EQ(r.status, 0) << r.output;
    return run.folder / "run";
  }();
  return dir;
}

fs::path copyOfRun(const std::string& name) {
  const fs::path dir = test::scratchFolder(name) / "run";
  fs::copy(simulatedRun(), dir, fs::copy_options::recursive);
  return dir;
}

PixelCorrection correctionFromYaml(const fs::path& yaml, const char* key) {
  const YAML::Node node = YAML::LoadFile(yaml.string())["stereo"][key];
  return {node[0].as<double>(), node[1].as<double>(), node[2].as<double>()};
}

/// The largest |fit^-1(truth(u_p)) - u_p| over every pinhole column of the image: how far a
/// reading the true lens gives lands from the pinhole model once `fit` corrects it [px].
double worstCorrectedError(const PixelCorrection& fit, const PixelCorrection& truth, int width) {
  double worst = 0.0;
  for (int u = 0; u < width; ++u) {
    worst = std::max(worst, std::abs(fit.pinhole(truth.measured(u)) - u));
  }
  return worst;
}

TEST(CameraCalibrationFromImages, TheFitReproducesTheTrueLensMapsAndTheReadingsFit) {
  const fs::path run = copyOfRun("camera_images_fit");
  ASSERT_TRUE(fs::exists(run / "pattern_frames.csv"));
  const test::CliResult images =
      test::runCli("calibrate camera " + run.string() + " --from-images --json --out " +
                   (run / "images.yaml").string());
  ASSERT_EQ(images.status, 0) << images.output;
  const std::string json = images.output.substr(images.output.find('{'));
  EXPECT_EQ(jsonString(json, "source"), "images");
  EXPECT_EQ(jsonNumber(json, "frames_used"), 10.0);
  EXPECT_EQ(jsonNumber(json, "frames_skipped"), 0.0);
  EXPECT_EQ(jsonNumber(json, "markers"), 9.0);
  EXPECT_EQ(jsonNumber(json, "frames"), 10.0);
  EXPECT_LE(jsonNumber(json, "max_residual_px"), 0.05);

  const test::CliResult readings = test::runCli(
      "calibrate camera " + run.string() + " --json --out " + (run / "readings.yaml").string());
  ASSERT_EQ(readings.status, 0) << readings.output;
  EXPECT_EQ(jsonString(readings.output, "source"), "readings");

  const StereoCamera truth = testing::trueCamera();
  const int width = truth.intrinsics.width_px;
  for (const char* key : {"left_correction", "right_correction"}) {
    const PixelCorrection& true_map =
        key[0] == 'l' ? truth.left_correction : truth.right_correction;
    const PixelCorrection from_images = correctionFromYaml(run / "images.yaml", key);
    const PixelCorrection from_readings = correctionFromYaml(run / "readings.yaml", key);
    // Measured (seed 5): 0.018 px left, 0.014 px right (seeds 1-8: 0.009-0.039 px). Ten
    // frames leave ~0.01 px of lighting shift and noise on each marker's mean, and the lens's
    // curvature moves a disk's centroid by 3 a2 var(u) = +0.006 / +0.015 px.
    EXPECT_LE(worstCorrectedError(from_images, true_map, width), 0.05) << key;
    // The two fits of one session agree as closely: 0.025 / 0.011 px (the readings' fit is
    // 0.006 / 0.005 px from the truth).
    EXPECT_LE(worstCorrectedError(from_images, from_readings, width), 0.05) << key;
    // Uncorrected, the same readings are pixels off: the bound above is not a loose one.
    EXPECT_GT(worstCorrectedError(PixelCorrection::identity(), true_map, width), 3.0) << key;
  }
}

TEST(CameraCalibrationFromImages, ARunWithoutTheReadingsFileUsesItsImages) {
  const fs::path run = copyOfRun("camera_images_only");
  fs::remove(run / io::kCameraPatternFile);
  const test::CliResult r = test::runCli("calibrate camera " + run.string() + " --json --out " +
                                         (run / "c.yaml").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(jsonString(r.output, "source"), "images");
  // The frames list itself is an input too.
  const test::CliResult file =
      test::runCli("calibrate camera " + (run / "pattern_frames.csv").string() + " --json --out " +
                   (run / "d.yaml").string());
  ASSERT_EQ(file.status, 0) << file.output;
  EXPECT_EQ(jsonString(file.output, "source"), "images");
  // Neither file: an error naming the directory and both files.
  fs::remove(run / "pattern_frames.csv");
  const test::CliResult none =
      test::runCli("calibrate camera " + run.string() + " --out " + (run / "e.yaml").string());
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.output.find(run.string() + ": neither camera_pattern.csv nor pattern_frames.csv"),
            std::string::npos)
      << none.output;
}

TEST(CameraCalibrationFromImages, FramesWithoutThePatternAreSkippedAndCounted) {
  const fs::path run = copyOfRun("camera_images_skipped");
  // Two frames whose left image shows the room instead (two of the thesis's disks): skipped.
  for (const char* frame : {"000003", "000007"}) {
    fs::copy_file(run / "images/left_000000.png",
                  run / (std::string("images/pattern_left_") + frame + ".png"),
                  fs::copy_options::overwrite_existing);
  }
  const test::CliResult r =
      test::runCli("calibrate camera " + run.string() + " --from-images --json --out " +
                   (run / "c.yaml").string() + " --report " + (run / "c.md").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(jsonNumber(r.output, "frames_used"), 8.0);
  EXPECT_EQ(jsonNumber(r.output, "frames_skipped"), 2.0);
  EXPECT_EQ(jsonNumber(r.output, "frames"), 8.0);
  std::ifstream report(run / "c.md");
  const std::string text((std::istreambuf_iterator<char>(report)), {});
  EXPECT_NE(text.find("frame 3: 0 matched disks, 9 markers"), std::string::npos) << text;

  // No usable frame at all: an error naming the frames file.
  for (int k = 0; k < 10; ++k) {
    fs::copy_file(run / "images/left_000000.png",
                  run / ("images/pattern_left_00000" + std::to_string(k) + ".png"),
                  fs::copy_options::overwrite_existing);
  }
  const test::CliResult none = test::runCli("calibrate camera " + run.string() +
                                            " --from-images --out " + (run / "d.yaml").string());
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.output.find((run / "pattern_frames.csv").string() +
                             ": none of its 10 frames shows the pattern's 9 markers"),
            std::string::npos)
      << none.output;
  EXPECT_FALSE(fs::exists(run / "d.yaml"));
}

TEST(CameraCalibrationFromImages, ADamagedImageIsAnErrorNamingIt) {
  const fs::path run = copyOfRun("camera_images_damaged");
  const fs::path damaged = run / "images/pattern_right_000004.png";
  const auto size = fs::file_size(damaged);
  fs::resize_file(damaged, size / 2);  // truncated, as a copy cut short would be
  const test::CliResult r = test::runCli("calibrate camera " + run.string() +
                                         " --from-images --out " + (run / "c.yaml").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find(damaged.string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(run / "c.yaml"));
}

TEST(CameraCalibrationFromImages, APatternFileGivesTheMarkersInAnyOrder) {
  const fs::path run = copyOfRun("camera_images_pattern");
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(run / name) << text;
    return (run / name).string();
  };
  // The default row listed right to left: markers are assigned by their column, not their
  // place in the file, so the fit is the default pattern's.
  std::string markers = "markers:\n";
  const CameraPattern row = defaultCameraPattern();
  for (auto it = row.markers_camera.rbegin(); it != row.markers_camera.rend(); ++it) {
    markers += "  - [" + std::to_string(it->x()) + ", " + std::to_string(it->y()) + ", 0]\n";
  }
  const std::string reversed = "disk_radius: 0.075\n" + markers;
  const std::string pattern = write("pattern.yaml", reversed);
  const test::CliResult with_file =
      test::runCli("calibrate camera " + run.string() + " --from-images --json --pattern " +
                   pattern + " --out " + (run / "a.yaml").string());
  const test::CliResult with_default =
      test::runCli("calibrate camera " + run.string() + " --from-images --json --out " +
                   (run / "b.yaml").string());
  ASSERT_EQ(with_file.status, 0) << with_file.output;
  ASSERT_EQ(with_default.status, 0) << with_default.output;
  // The same fit up to the rounding of its sums, which run in the file's order.
  for (const char* camera : {"left", "right"}) {
    for (int i = 0; i < 3; ++i) {
      const double expected = jsonNumber(with_default.output, camera, i);
      EXPECT_NEAR(jsonNumber(with_file.output, camera, i), expected, 1e-9 * std::abs(expected))
          << camera << " " << i;
    }
  }
  // A wrong radius: the matcher's size test refuses every pair, so no frame is usable.
  const std::string large = write("large.yaml", "disk_radius: 0.2\n" + markers);
  const test::CliResult wrong_size =
      test::runCli("calibrate camera " + run.string() + " --from-images --pattern " + large +
                   " --out " + (run / "c.yaml").string());
  EXPECT_EQ(wrong_size.status, 1);
  EXPECT_NE(wrong_size.output.find("none of its 10 frames"), std::string::npos)
      << wrong_size.output;
  // A malformed file: an error naming it and the entry.
  const std::string bad = write("bad.yaml", "markers:\n  - [1.0, 0.0, 0.0]\n  - [1.0, 0.5]\n");
  const test::CliResult malformed =
      test::runCli("calibrate camera " + run.string() + " --from-images --pattern " + bad +
                   " --out " + (run / "d.yaml").string());
  EXPECT_EQ(malformed.status, 1);
  EXPECT_NE(malformed.output.find(bad + ":3: key 'markers[1]'"), std::string::npos)
      << malformed.output;
  // --pattern with only readings to calibrate from is refused, not ignored: a usage error.
  const test::CliResult readings = test::runCli("calibrate camera " + run.string() + " --pattern " +
                                                pattern + " --out " + (run / "e.yaml").string());
  EXPECT_EQ(readings.status, 2);
  EXPECT_NE(readings.output.find("--pattern"), std::string::npos) << readings.output;
}

/// One rendered frame of the default pattern seen by the true head.
struct RenderedPattern {
  GreyImage left, right;
};

RenderedPattern renderPattern(std::int64_t frame) {
  StereoTruth truth = defaultStereoTruth();
  truth.camera.left_correction = testing::trueCamera().left_correction;
  truth.camera.right_correction = testing::trueCamera().right_correction;
  const StereoScene scene = cameraPatternScene(defaultCameraPattern());
  const Pose2 T_world_platform = cameraPatternPlatformPose(truth.camera);
  return {renderStereoView(scene, truth.camera, T_world_platform, StereoSide::kLeft, truth.effects,
                           11, frame),
          renderStereoView(scene, truth.camera, T_world_platform, StereoSide::kRight, truth.effects,
                           11, frame)};
}

TEST(PatternExtraction, ReadsEveryMarkerWhereTheTrueHeadImagesIt) {
  const CameraPattern pattern = defaultCameraPattern();
  const StereoCamera nominal;  // the thesis's example lens maps, not the true ones
  const StereoCamera truth = testing::trueCamera();
  const RenderedPattern images = renderPattern(0);
  const vision::PatternFrame frame =
      vision::extractPatternFrame(images.left, images.right, nominal, pattern.markers_camera, 4,
                                  vision::patternExtractionConfig(pattern.disk_radius_m));
  ASSERT_EQ(frame.readings.size(), 9u) << frame.skipped_because;
  EXPECT_TRUE(frame.skipped_because.empty());
  double worst = 0.0;
  for (std::size_t k = 0; k < 9; ++k) {
    const CameraPatternReading& r = frame.readings[k];
    EXPECT_EQ(r.frame, 4);
    EXPECT_EQ(r.marker, static_cast<std::int64_t>(k));
    EXPECT_EQ(r.p_camera, pattern.markers_camera[k]);
    const StereoPixels expected = *projectMeasured(truth, pattern.markers_camera[k]);
    for (const double e :
         {r.pixels.u_left - expected.u_left, r.pixels.u_right - expected.u_right,
          r.pixels.v_left - expected.v_left, r.pixels.v_right - expected.v_right}) {
      worst = std::max(worst, std::abs(e));
    }
  }
  // Measured over 50 frames: 0.045 px RMS, 0.093 px worst. With the perspective correction on,
  // the lens maps' unknown difference showed as a tilt and moved the columns by up to 0.25 px.
  EXPECT_LE(worst, 0.12);
}

TEST(PatternExtraction, ARowShiftedByMoreThanHalfAGapIsSkippedNotGuessed) {
  const RenderedPattern images = renderPattern(1);
  const StereoCamera nominal;
  const vision::ExtractionConfig config = vision::patternExtractionConfig(0.075);
  // Markers listed 0.05 m left of where they are (~14 px of a ~34 px half gap): still each
  // disk's nearest; 0.15 m (~41 px): each disk is nearer another marker's column.
  for (const double shift_m : {0.05, 0.15}) {
    CameraPattern listed = defaultCameraPattern();
    for (Eigen::Vector3d& p : listed.markers_camera) {
      p.y() += shift_m;
    }
    const vision::PatternFrame frame = vision::extractPatternFrame(
        images.left, images.right, nominal, listed.markers_camera, 1, config);
    if (shift_m < 0.1) {
      EXPECT_EQ(frame.readings.size(), 9u) << frame.skipped_because;
    } else {
      EXPECT_TRUE(frame.readings.empty());
      EXPECT_NE(frame.skipped_because.find("more than half the gap"), std::string::npos)
          << frame.skipped_because;
    }
  }
}

TEST(PatternExtraction, RefusesMarkersItCannotOrder) {
  const RenderedPattern images = renderPattern(2);
  const StereoCamera nominal;
  const vision::ExtractionConfig config = vision::patternExtractionConfig(0.075);
  // Two markers on one ray from the left camera image at one column.
  const std::vector<Eigen::Vector3d> same_column{{1.0, 0.06, 0.0}, {2.0, 0.06, 0.0}};
  EXPECT_THROW(
      vision::extractPatternFrame(images.left, images.right, nominal, same_column, 0, config),
      std::invalid_argument);
  const std::vector<Eigen::Vector3d> behind{{1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0}};
  EXPECT_THROW(vision::extractPatternFrame(images.left, images.right, nominal, behind, 0, config),
               std::invalid_argument);
}

TEST(CameraPatternScene, PutsTheHeadAtTheOriginAndRefusesWhatItCannotRender) {
  StereoCamera camera = testing::trueCamera();
  camera.T_platform_camera = Pose2(0.3, -0.1, 0.4);
  const Pose2 T_world_camera = cameraPatternPlatformPose(camera) * camera.T_platform_camera;
  EXPECT_NEAR(T_world_camera.translation().norm(), 0.0, 1e-15);
  EXPECT_NEAR(T_world_camera.heading(), 0.0, 1e-15);
  const StereoScene scene = cameraPatternScene(defaultCameraPattern());
  ASSERT_EQ(scene.disks.size(), 9u);
  EXPECT_DOUBLE_EQ(scene.room.x_max_m, 1.0);  // the wall the cards are on
  EXPECT_LT(scene.room.x_min_m, 0.0);         // the head inside the room
  CameraPattern off_axis = defaultCameraPattern();
  off_axis.markers_camera[3].z() = 0.2;
  EXPECT_THROW(cameraPatternScene(off_axis), std::invalid_argument);
  CameraPattern behind = defaultCameraPattern();
  behind.markers_camera[0].x() = 0.0;
  EXPECT_THROW(cameraPatternScene(behind), std::invalid_argument);
}

}  // namespace
}  // namespace omniloc
