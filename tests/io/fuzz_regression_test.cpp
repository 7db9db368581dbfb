// Regression tests of what the readers' fuzzers found (docs/reliability.md, "Fuzzing"); each
// input is also kept in the target's seed corpus, fuzz/corpus/TARGET/.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include "omniloc/io/dataset_import.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/run_directory.hpp"
#include "omniloc/io/stereo_files.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"
#include "omniloc/io/yaml_config.hpp"
#include "omniloc/io/yaml_file.hpp"
#include "omniloc/sensors/tracker_calibration.hpp"
#include "support/temp_path.hpp"
#include "support/thrown_errors.hpp"

namespace omniloc::io {

namespace {

namespace fs = std::filesystem;

fs::path writeFile(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// Robot 1's files of a small MRCLAM data set, with `odometry` as Robot1_Odometry.dat and
/// `other` as Robot2_Odometry.dat (which only sets the time origin).
fs::path mrclamWith(const std::string& name, const std::string& odometry,
                    const std::string& other) {
  const fs::path dir = testing::freshTempFolder(name);
  writeFile(dir / "Robot1_Odometry.dat", odometry);
  writeFile(dir / "Robot1_Measurement.dat", "1248444187.160 63 3.787 -0.257\n");
  writeFile(dir / "Robot1_Groundtruth.dat", "1248444187.150 1.0 -3.0 2.0\n");
  writeFile(dir / "Barcodes.dat", "6 63\n");
  writeFile(dir / "Landmark_Groundtruth.dat", "6 0.588 -4.282 0.00004 0.00027\n");
  writeFile(dir / "Robot2_Odometry.dat", other);
  return dir;
}

}  // namespace

// mrclam_import: a time of 20 digits overflowed int64 while its digits were read (UBSan).
TEST(FuzzRegression, MrclamTimeWithTooManyDigitsIsAnInputError) {
  const fs::path dir =
      mrclamWith("long_time", "12484441871248444187.156 0.086 -0.398\n", "1248444187.1 0 0\n");
  const InputError e = testing::inputError([&] { importMrclam(dir.string(), 1); });
  EXPECT_EQ(e.file(), (dir / "Robot1_Odometry.dat").string());
  EXPECT_EQ(e.line(), 1);
  EXPECT_NE(std::string(e.what()).find("0 to 9e9"), std::string::npos) << e.what();
}

// mrclam_import: times of opposite signs near +-9e9 s overflowed their int64 difference to the
// time origin. Epoch times are not negative.
TEST(FuzzRegression, MrclamNegativeTimeIsAnInputError) {
  const fs::path dir =
      mrclamWith("negative_time", "9000000000 0.086 -0.398\n-9000000000 0.086 -0.398\n", "");
  const InputError e = testing::inputError([&] { importMrclam(dir.string(), 1); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.column(), 1);
}

// mrclam_import: a line of only a form feed in another robot's file has no field, and the
// time origin's reader took the first of none.
TEST(FuzzRegression, MrclamFieldlessLineInAnotherRobotsFileIsAnInputError) {
  const fs::path dir = mrclamWith("form_feed", "1248444187.156 0.086 -0.398\n", "\f\n");
  const InputError e = testing::inputError([&] { importMrclam(dir.string(), 1); });
  EXPECT_EQ(e.file(), (dir / "Robot2_Odometry.dat").string());
  EXPECT_EQ(e.line(), 1);
}

// run_yaml: a run.yaml that is a scalar or a list threw yaml-cpp's BadSubscript.
TEST(FuzzRegression, RunYamlThatIsNoMappingIsAConfigError) {
  for (const std::string text : {"odometry\n", "- wheels\n- twist\n"}) {
    const fs::path dir = testing::freshTempFolder("run_yaml_scalar");
    writeFile(dir / "run.yaml", text);
    EXPECT_THROW(readRunInfo(dir.string()), ConfigError) << text;
  }
}

// run_yaml (finding 10): yaml-cpp read control characters and bytes that are not UTF-8 into
// RunInfo::extra and the sensor names, and keys that its writer made longer than YAML's 1024
// characters of an implicit key; the writer escaped or replaced them, so writeRunInfo wrote a
// run.yaml that read back otherwise or not at all (fuzz/corpus/run_yaml/finding_*). YAML allows
// none of them, and loadYamlFile refuses them, naming the line and key.
TEST(FuzzRegression, RunYamlWithTextYamlDoesNotAllowIsAnInputError) {
  const std::string head = "odometry: wheels\nplatform: {preset: rectangle, half_length: 0.3}\n";
  const std::string cases[] = {
      head + "format_version\x04\x04\x84\x04\xC7\xC7: 1\n",  // control bytes in a key
      head + "sensors: [odometry, gy\xFF\xFFro]\n",          // not UTF-8 in a sensor name
      head + "'" + std::string(300, '"') + "': 1\n"};        // written back: 602 characters
  for (const std::string& text : cases) {
    const fs::path dir = testing::freshTempFolder("run_yaml_text");
    writeFile(dir / "run.yaml", text);
    const InputError e = testing::inputError([&] { readRunInfo(dir.string()); });
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_FALSE(e.field().empty()) << e.what();
  }
}

// run_yaml (finding 10): what loadYamlFile takes, writeRunInfo writes back as it was read: tab
// and line feed, quotes, Unicode, a key of the most bytes whose quoted form doubles, aliases,
// tags, flow style.
TEST(FuzzRegression, RunYamlOfAnyTextYamlAllowsWritesBackTheSame) {
  const fs::path dir = testing::freshTempFolder("run_yaml_round_trip");
  writeFile(dir / "run.yaml",
            "odometry: wheels\nplatform: {preset: thesis}\nsensors: [odometry, \"g\\ty\\nro\"]\n"
            "note: \"x\\ty\\nz \\\" ' \xC2\xA0\xE2\x80\xA8 \xF0\x9F\x99\x82\"\n'" +
                std::string(kMaxYamlKeyBytes, '"') +
                "': 1\nshared: &a {k: [1, 2]}\nagain: *a\ntagged: !custom value\n");
  const RunInfo info = readRunInfo(dir.string());
  const fs::path copy = testing::freshTempFolder("run_yaml_round_trip_copy");
  writeRunInfo(copy.string(), info);
  const RunInfo again = readRunInfo(copy.string());
  EXPECT_EQ(again.sensors, info.sensors);
  EXPECT_EQ(again.sensors[1], "g\ty\nro");
  EXPECT_EQ(again.extra["note"].as<std::string>(), info.extra["note"].as<std::string>());
  EXPECT_EQ(again.extra[std::string(kMaxYamlKeyBytes, '"')].as<int>(), 1);
  EXPECT_EQ(again.extra["again"]["k"][1].as<int>(), 2);
  const fs::path third = testing::freshTempFolder("run_yaml_round_trip_third");
  writeRunInfo(third.string(), again);
  const auto text = [](const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(text(third / "run.yaml"), text(copy / "run.yaml"));
}

// estimator_config, tracker_calibration: a list as a key ("? [a, b]") threw yaml-cpp's
// TypedBadConversion, naming no key.
TEST(FuzzRegression, ListAsAKeyIsAConfigError) {
  const YAML::Node root = YAML::Load("gyro: {scale: 1}\n? [complex, key]\n: 1\n");
  EXPECT_THROW(estimatorConfigFromYaml(root, "test.yaml"), ConfigError);
  EXPECT_THROW(estimatorConfigFromYaml(YAML::Load("gyro: {? [a]: 1}"), "test.yaml"), ConfigError);
  EXPECT_THROW(trackerCalibrationFromYaml(YAML::Load("{? [xs]: [0, 1]}"), "table.yaml"),
               ConfigError);
  // `estimate --config` merges the files first: the key is kept for the reader to reject.
  YAML::Node merged(YAML::NodeType::Map);
  EXPECT_NO_THROW(mergeYaml(merged, root));
  EXPECT_THROW(estimatorConfigFromYaml(merged, "test.yaml"), ConfigError);
}

// estimator_config: a tracker.calibration path too long to stat threw std::filesystem_error.
TEST(FuzzRegression, CalibrationPathTooLongToStatIsAnInputError) {
  const YAML::Node root = YAML::Load("tracker: {calibration: " + std::string(5000, 'x') + "}");
  EXPECT_THROW(estimatorConfigFromYaml(root, "test.yaml"), InputError);
}

// stereo_frames_csv: the reader took a file name holding a carriage return (or a quote), which
// writeStereoFrames then refused to write.
TEST(FuzzRegression, StereoFrameFileNameWithLineBreakOrQuoteIsAnInputError) {
  const fs::path dir = testing::freshTempFolder("stereo_frames");
  for (const std::string name : {"i\rmages/right.png", "right\".png"}) {
    const fs::path path = writeFile(dir / "stereo_frames.csv",
                                    "t,frame,left_file,right_file\n0.1,0,left.png," + name + "\n");
    const InputError e = testing::inputError([&] { readStereoFrames(path.string()); });
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.column(), 4);
  }
}

// tracker_calibration: a covariance (cxx, cxy, cyy) = (0, 0, -1) passed TrackerGrid::validate:
// with cxx = 0 the determinant cannot tell a negative cyy.
TEST(FuzzRegression, TrackerTableWithANegativeVarianceIsAConfigError) {
  const YAML::Node table = YAML::Load(
      "xs: [0, 1]\nys: [0, 1]\nmeasured: [[0, 0], [1, 0], [0, 1], [1, 1]]\n"
      "covariance: [[0, 0, -1], [1, 0, 1], [1, 0, 1], [1, 0, 1]]\n");
  EXPECT_THROW(trackerCalibrationFromYaml(table, "table.yaml"), ConfigError);
}

// tracker_calibration: a reading at a grid point solves to (s, t) a rounding error outside the
// cell, where a bilinear weight is negative; with corner covariances of very different sizes
// the fix's blended covariance was not PSD (fuzz/corpus/tracker_calibration/
// finding_blend_outside_cell.yaml).
TEST(FuzzRegression, AFixAtAGridPointHasAPsdCovariance) {
  const TrackerCalibrationFile file = trackerCalibrationFromYaml(
      YAML::Load("xs: [0, 0.5]\nys: [0, 0.5]\ninterpolation: bilinear\nmeasured:\n"
                 "  - [0.0016708335944261344, -0.077938886296317816]\n"
                 "  - [0.51982905762076903, -0.0772336563718546]\n"
                 "  - [-0.008574212279066188, 0.42781289135230249]\n"
                 "  - [0.50874934472961753, 0.4298229463930518]\ncovariance:\n"
                 "  - [8.6256819666230633e-06, 2.3737209455040696e-06, 8.9381543840664793e-06]\n"
                 "  - [9.074078357260108e-06, 2.8356217925168162e-06, 8.4886018118305975e-06]\n"
                 "  - [8.8143612605872229e-06, 3.4437805091658807e-06, 9.4319310522663477e-06]\n"
                 "  - [9.4568077102933095e-06, 3.1306438835157755e-06, 924121265423610054e-03]\n"),
      "table.yaml");
  const TrackerCalibration calibration(file.grid, 0.03, {.interpolation = file.interpolation});
  int fixes = 0;
  for (const Eigen::Vector2d& raw : file.grid.measured) {
    const std::optional<CorrectedFix> fix = calibration.correct(raw);
    if (!fix) {
      continue;  // a corner on the mesh's edge may be just outside it
    }
    ++fixes;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(fix->covariance);
    EXPECT_GE(eigen.eigenvalues().minCoeff(), -1e-9 * (1.0 + fix->covariance.cwiseAbs().maxCoeff()))
        << "at " << raw.transpose() << ":\n"
        << fix->covariance;
  }
  EXPECT_GT(fixes, 0);
}

}  // namespace omniloc::io
