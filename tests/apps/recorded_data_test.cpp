// Recorded data, scored as docs/accuracy.md scores it: import, estimate with no config (the
// pose from the first landmark sightings), evaluate against the motion capture. The bounds are
// the figures recorded in docs/accuracy.md with a margin, so that a regression fails here.
// The data sets live beside the checkout (../shared/data); they are never copied into the repo.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "apps/cli_json.hpp"
#include "apps/cli_support.hpp"

namespace omniloc {

namespace {

namespace fs = std::filesystem;
using test::runCli;

struct Scores {
  double rmse_position = 0.0;
  double rmse_heading = 0.0;
  double nees_mean = 0.0;
};

double jsonValue(const std::string& json, const std::string& key) {
  return test::jsonNumber(json, key);
}

Scores importEstimateEvaluate(const std::string& import_args, const std::string& name) {
  const fs::path run = test::scratchFolder("recorded_" + name);
  const test::CliResult imported = runCli("import " + import_args + " --out " + run.string());
  EXPECT_EQ(imported.status, 0) << imported.output;
  const std::string estimate = (run / "estimate.csv").string();
  const test::CliResult estimated = runCli("estimate " + run.string() + " --out " + estimate);
  EXPECT_EQ(estimated.status, 0) << estimated.output;
  const test::CliResult scored = runCli("evaluate " + run.string() + " " + estimate + " --json");
  EXPECT_EQ(scored.status, 0) << scored.output;
  return {jsonValue(scored.output, "rmse_position"), jsonValue(scored.output, "rmse_heading"),
          jsonValue(scored.output, "nees_mean")};
}

const fs::path kData(OMNILOC_SHARED_DATA_DIR);

}  // namespace

TEST(RecordedData, LostInTheWoods) {
  if (!fs::exists(kData / "utias-lost-in-the-woods")) {
    GTEST_SKIP() << "no " << kData << "/utias-lost-in-the-woods";
  }
  const Scores s =
      importEstimateEvaluate("litw " + (kData / "utias-lost-in-the-woods").string(), "litw");
  // Recorded: 0.0228 m, 0.0110 rad, NEES 5.70 (docs/accuracy.md); the target is
  // 0.025 m with the NEES in [1, 6].
  EXPECT_LT(s.rmse_position, 0.025);
  EXPECT_LT(s.rmse_heading, 0.015);
  EXPECT_GE(s.nees_mean, 1.0);
  EXPECT_LE(s.nees_mean, 6.0);
}

TEST(RecordedData, MrclamDataset6EveryRobot) {
  const fs::path dataset = kData / "mrclam" / "MRCLAM_Dataset6";
  if (!fs::exists(dataset)) {
    GTEST_SKIP() << "no " << dataset;
  }
  // Recorded per robot (docs/accuracy.md): RMSE 0.129, 0.179, 0.149, 0.227, 0.160 m.
  const double recorded[] = {0.129, 0.179, 0.149, 0.227, 0.160};
  double sum = 0.0;
  for (int robot = 1; robot <= 5; ++robot) {
    const Scores s =
        importEstimateEvaluate("mrclam " + dataset.string() + " --robot " + std::to_string(robot),
                               "mrclam" + std::to_string(robot));
    EXPECT_LT(s.rmse_position, 1.1 * recorded[robot - 1]) << "robot " << robot;
    // Above the [1, 6] band on every robot (12-34, docs/accuracy.md): bounded here so that it
    // does not get worse unnoticed.
    EXPECT_LT(s.nees_mean, 42.0) << "robot " << robot;
    EXPECT_GE(s.nees_mean, 1.0) << "robot " << robot;
    sum += s.rmse_position;
  }
  EXPECT_LT(sum / 5.0, 0.18);  // recorded 0.169; the dead reckoning's is 2.67 m
}

TEST(RecordedData, CalibrationsOfLostInTheWoods) {
  if (!fs::exists(kData / "utias-lost-in-the-woods")) {
    GTEST_SKIP() << "no " << kData << "/utias-lost-in-the-woods";
  }
  const fs::path run = test::scratchFolder("recorded_litw_calibration");
  ASSERT_EQ(runCli("import litw " + (kData / "utias-lost-in-the-woods").string() + " --out " +
                   run.string())
                .status,
            0);
  // The README: omega about 5 % too large, v right, no lag; docs/accuracy.md: the scans 65 ms
  // after the poses they saw.
  const test::CliResult twist =
      runCli("calibrate twist " + run.string() + " --out " + (run / "t.yaml").string() + " --json");
  ASSERT_EQ(twist.status, 0) << twist.output;
  EXPECT_NEAR(jsonValue(twist.output, "scale_angular"), 0.953, 0.005);
  EXPECT_NEAR(jsonValue(twist.output, "scale_linear"), 0.996, 0.01);
  EXPECT_NEAR(jsonValue(twist.output, "latency"), 0.0, 0.02);
  const test::CliResult sensor = runCli("calibrate landmark-sensor " + run.string() + " --out " +
                                        (run / "l.yaml").string() + " --json");
  ASSERT_EQ(sensor.status, 0) << sensor.output;
  EXPECT_NEAR(jsonValue(sensor.output, "delay"), 0.065, 0.01);
  EXPECT_NEAR(jsonValue(sensor.output, "bearing_std"), 0.0166, 0.003);
  // The config they write is an estimator config.
  const test::CliResult estimated =
      runCli("estimate " + run.string() + " --config " + (run / "l.yaml").string() + " --out " +
             (run / "e.csv").string());
  EXPECT_EQ(estimated.status, 0) << estimated.output;
  EXPECT_NE(runCli("estimate " + run.string() + " --landmarks augmented --out " +
                   (run / "a.csv").string())
                .status,
            0);
}

}  // namespace omniloc
