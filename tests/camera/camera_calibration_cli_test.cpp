// `omniloc calibrate camera` driven as a user would.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>

#include "apps/cli_json.hpp"
#include "apps/cli_support.hpp"
#include "omniloc/io/camera_pattern_file.hpp"
#include "omniloc/sim/camera_pattern.hpp"

namespace omniloc {
namespace {

namespace fs = std::filesystem;

using test::jsonNumber;

fs::path patternRun(const std::string& name) {
  const fs::path dir = test::scratchFolder(name);
  StereoCamera truth;
  truth.left_correction = {2.0e-5, 0.985, 4.0};
  truth.right_correction = {5.0e-5, 0.97, -1.0};
  io::writeCameraPattern((dir / io::kCameraPatternFile).string(),
                         simulateCameraPattern(truth, defaultCameraPattern(), 100, 0.0516, 3));
  return dir;
}

TEST(CliCalibrateCamera, JsonAndYamlFromARunDirectory) {
  const fs::path dir = patternRun("camera_calibration");
  const fs::path yaml = dir / "camera.yaml";
  const test::CliResult r =
      test::runCli("calibrate camera " + dir.string() + " --json --out " + yaml.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string json = r.output.substr(r.output.find('{'));
  EXPECT_NEAR(jsonNumber(json, "left", 0), 2.0e-5, 2e-6);
  EXPECT_NEAR(jsonNumber(json, "left", 1), 0.985, 2e-3);
  EXPECT_NEAR(jsonNumber(json, "left", 2), 4.0, 0.2);
  EXPECT_NEAR(jsonNumber(json, "right", 0), 5.0e-5, 2e-6);
  EXPECT_NEAR(jsonNumber(json, "right", 2), -1.0, 0.2);
  EXPECT_LE(jsonNumber(json, "max_residual_px"), 0.05);
  EXPECT_EQ(jsonNumber(json, "markers"), 9.0);
  EXPECT_EQ(jsonNumber(json, "frames"), 100.0);
  EXPECT_EQ(test::jsonString(json, "source"), "readings");
  // The YAML is a config section the estimator reads.
  const YAML::Node config = YAML::LoadFile(yaml.string());
  ASSERT_TRUE(config["stereo"]);
  EXPECT_EQ(config["stereo"]["left_correction"].size(), 3u);
  EXPECT_EQ(config["stereo"]["right_correction"].size(), 3u);
  EXPECT_NEAR(config["stereo"]["right_correction"][0].as<double>(), jsonNumber(json, "right", 0),
              1e-15);
  ASSERT_EQ(config["stereo"]["pixel_variance"].size(), 2u);
  EXPECT_NEAR(config["stereo"]["pixel_variance"][0].as<double>(), 2.666e-3, 0.5e-3);
}

TEST(CliCalibrateCamera, TakesTheCsvFileAndNamesABadOne) {
  const fs::path dir = patternRun("camera_calibration_file");
  const fs::path csv = dir / io::kCameraPatternFile;
  EXPECT_EQ(test::runCli("calibrate camera " + csv.string() + " --out " + (dir / "c.yaml").string())
                .status,
            0);
  std::ofstream(csv, std::ios::app) << "100,0,1,1,0,x,240,10,240\n";
  const test::CliResult r =
      test::runCli("calibrate camera " + dir.string() + " --out " + (dir / "d.yaml").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find(csv.string() + ":902:6: field 'u_left'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "d.yaml"));
}

}  // namespace
}  // namespace omniloc
