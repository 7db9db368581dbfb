// Reading trajectories of any tool (omniloc estimate, TUM, plain CSV), and the byte-order mark
// that every CSV and YAML reader skips.

#include "omniloc/io/trajectory_files.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/run_directory.hpp"
#include "omniloc/io/yaml_config.hpp"
#include "support/temp_path.hpp"

namespace omniloc::io {

namespace {

constexpr const char* kBom = "\xEF\xBB\xBF";

/// Expects `read` to throw an InputError naming the file, line, column and field.
void expectError(const std::function<void()>& read, const std::string& path, int line, int column,
                 const std::string& field, const std::string& words) {
  try {
    read();
    ADD_FAILURE() << "expected an error reading " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

void expectAutoError(const std::string& name, const std::string& text, int line, int column,
                     const std::string& field, const std::string& words) {
  const std::string path = testing::writeTempFile(name, text);
  expectError([&] { readTrajectory(path); }, path, line, column, field, words);
}

std::vector<EstimateRow> sampleRows() {
  std::vector<EstimateRow> rows(3);
  const double headings[] = {0.25, std::numbers::pi - 1e-9, -std::numbers::pi + 1e-3};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    rows[k].t_s = 0.5 * static_cast<double>(k);
    rows[k].T_world_platform = Pose2(1.0 + 0.1 * static_cast<double>(k), -2.0, headings[k]);
    rows[k].covariance << 4e-4, 1e-5, 2e-6, 1e-5, 3e-4, 1e-6, 2e-6, 1e-6, 1e-5;
  }
  return rows;
}

void expectSamePoses(const std::vector<EstimateRow>& read, const std::vector<EstimateRow>& want) {
  ASSERT_EQ(read.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) {
    EXPECT_DOUBLE_EQ(read[k].t_s, want[k].t_s) << k;
    EXPECT_NEAR(read[k].T_world_platform.x(), want[k].T_world_platform.x(), 1e-15) << k;
    EXPECT_NEAR(read[k].T_world_platform.y(), want[k].T_world_platform.y(), 1e-15) << k;
    EXPECT_NEAR(
        angleDifference(read[k].T_world_platform.heading(), want[k].T_world_platform.heading()),
        0.0, 1e-12)
        << k;
  }
}

}  // namespace

TEST(TrajectoryFiles, FormatNamesRoundTrip) {
  for (const TrajectoryFormat f : {TrajectoryFormat::kAuto, TrajectoryFormat::kOmniloc,
                                   TrajectoryFormat::kTum, TrajectoryFormat::kCsv}) {
    EXPECT_EQ(parseTrajectoryFormat(toString(f)), f);
  }
  EXPECT_THROW(parseTrajectoryFormat("kitti"), std::invalid_argument);
}

TEST(TrajectoryFiles, OmnilocEstimateIsDetectedAndKeepsItsCovariance) {
  const std::string path = testing::writeTempFile("estimate.csv", "");
  const std::vector<EstimateRow> rows = sampleRows();
  writeEstimate(path, rows);
  EXPECT_EQ(detectTrajectoryFormat(path), TrajectoryFormat::kOmniloc);
  const Trajectory read = readTrajectory(path);
  EXPECT_EQ(read.format, TrajectoryFormat::kOmniloc);
  EXPECT_TRUE(read.has_covariance);
  expectSamePoses(read.rows, rows);
  EXPECT_DOUBLE_EQ(read.rows[2].covariance(0, 2), 2e-6);
  EXPECT_DOUBLE_EQ(read.rows[2].covariance(2, 0), 2e-6);
}

TEST(TrajectoryFiles, TumWrittenByEstimateReadsBackTheSameHeadings) {
  const std::string path = testing::writeTempFile("estimate.tum", "");
  const std::vector<EstimateRow> rows = sampleRows();
  writeEstimate(path, rows, EstimateFormat::kTum);  // starts with a '# t tx ty ...' comment
  EXPECT_EQ(detectTrajectoryFormat(path), TrajectoryFormat::kTum);
  const Trajectory read = readTrajectory(path);
  EXPECT_EQ(read.format, TrajectoryFormat::kTum);
  EXPECT_FALSE(read.has_covariance);
  expectSamePoses(read.rows, rows);  // headings near +-pi included
  EXPECT_TRUE(read.rows[0].covariance.isZero());
}

TEST(TrajectoryFiles, TumFromAnotherToolWithTabsTiltAndUnixTimes) {
  // Yaw 0.7 after a roll of 0.3 (q = q_yaw * q_roll), a quaternion off unit norm by 1e-4.
  const double cy = std::cos(0.35);
  const double sy = std::sin(0.35);
  const double cr = std::cos(0.15);
  const double sr = std::sin(0.15);
  const double s = 1.0001;
  char row[256];
  std::snprintf(row, sizeof row, "1305031102.175304\t1.5 -2 0.4\t%.9f %.9f %.9f %.9f\n",
                s * cy * sr, s * sy * sr, s * sy * cr, s * cy * cr);
  const std::string path = testing::writeTempFile("tool.tum", std::string("\n") + row);
  const std::vector<TimedPose> poses = readTum(path);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_DOUBLE_EQ(poses[0].t_s, 1305031102.175304);
  EXPECT_NEAR(poses[0].T_world_platform.heading(), 0.7, 1e-8);
  EXPECT_DOUBLE_EQ(poses[0].T_world_platform.x(), 1.5);
}

TEST(TrajectoryFiles, YawFromQuaternionIsIndependentOfItsNorm) {
  for (const double yaw : {0.0, 1.0, -2.5, std::numbers::pi - 1e-6}) {
    const double z = std::sin(0.5 * yaw);
    const double w = std::cos(0.5 * yaw);
    EXPECT_NEAR(angleDifference(yawFromQuaternion(0, 0, z, w), yaw), 0.0, 1e-12) << yaw;
    EXPECT_NEAR(angleDifference(yawFromQuaternion(0, 0, 3 * z, 3 * w), yaw), 0.0, 1e-12) << yaw;
    EXPECT_NEAR(angleDifference(yawFromQuaternion(0, 0, -z, -w), yaw), 0.0, 1e-12) << yaw;
  }
}

TEST(TrajectoryFiles, PlainCsvIgnoresAndNamesTrailingColumns) {
  const std::string path = testing::writeTempFile(
      "tool.csv", "# from another tool\nt, x, y, psi, speed\n0,1,2,0.5,9\n1,1.5,2,0.6,nan\n");
  EXPECT_EQ(detectTrajectoryFormat(path), TrajectoryFormat::kCsv);
  const Trajectory read = readTrajectory(path);
  EXPECT_EQ(read.format, TrajectoryFormat::kCsv);
  EXPECT_FALSE(read.has_covariance);
  EXPECT_EQ(read.ignored_columns, std::vector<std::string>{"speed"});
  ASSERT_EQ(read.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(read.rows[1].T_world_platform.heading(), 0.6);
  // groundtruth.csv is a trajectory too.
  EXPECT_EQ(readTrajectory(testing::writeTempFile("truth.csv", "t,x,y,psi\n0,0,0,0\n")).format,
            TrajectoryFormat::kCsv);
}

TEST(TrajectoryFiles, TheFormatCanBeForced) {
  const std::string path = testing::writeTempFile("forced.csv", "");
  writeEstimate(path, sampleRows());
  const Trajectory poses_only = readTrajectory(path, TrajectoryFormat::kCsv);
  EXPECT_FALSE(poses_only.has_covariance);
  EXPECT_EQ(poses_only.ignored_columns.size(), 6u);
  // A CSV is no TUM file: the error says what a TUM row is.
  expectError([&] { readTrajectory(path, TrajectoryFormat::kTum); }, path, 1, 2, "tx",
              "t tx ty tz qx qy qz qw");
  const std::string tum = testing::writeTempFile("forced.tum", "0 1 2 0 0 0 0 1\n");
  expectError([&] { readTrajectory(tum, TrajectoryFormat::kOmniloc); }, tum, 1, 1, "t",
              "header has");
}

TEST(TrajectoryFiles, UnknownLayoutsAreErrorsAtTheirFirstLine) {
  expectAutoError("noheader.csv", "# c\n0,1,2,0.5\n", 2, 0, "", "header starting t,x,y,psi");
  expectAutoError("names.csv", "time,x,y,yaw\n0,1,2,0.5\n", 1, 0, "", "time,x,y,yaw");
  expectAutoError("seven.tum", "0 1 2 0 0 0 1\n", 1, 0, "", "eight numbers");
  expectAutoError("words.tum", "timestamp tx ty tz qx qy qz qw\n", 1, 0, "", "eight numbers");
  expectAutoError("empty.txt", "# nothing\n\n", 0, 0, "", "empty file");
  // A covariance the file means to give is not dropped without being asked.
  expectAutoError("partcov.csv", "t,x,y,psi,cov_xx,cov_yy\n0,1,2,3,1,1\n", 1, 5, "cov_xx",
                  "format csv");
}

TEST(TrajectoryFiles, BadRowsNameTheirLineColumnAndField) {
  expectAutoError("short.tum", "0 1 2 0 0 0 0 1\n1 1 2 0 0 0 0\n", 2, 8, "qw", "7 fields");
  expectAutoError("long.tum", "0 1 2 0 0 0 0 1\n1 1 2 0 0 0 0 1 9\n", 2, 9, "", "9 fields");
  expectAutoError("text.tum", "0 1 2 0 0 0 0 1\n1 1 abc 0 0 0 0 1\n", 2, 3, "ty", "'abc'");
  expectAutoError("nan.tum", "0 1 2 0 0 0 0 1\n1 1 nan 0 0 0 0 1\n", 2, 3, "ty", "non-finite");
  expectAutoError("norm.tum", "0 1 2 0 0 0 0 1\n1 1 2 0 0 0 0 0.5\n", 2, 5, "qx", "norm 0.5");
  expectAutoError("time.tum", "0 1 2 0 0 0 0 1\n0 1 2 0 0 0 0 1\n", 2, 1, "t", "does not increase");
  expectAutoError("time.csv", "t,x,y,psi\n1,0,0,0\n0.5,0,0,0\n", 3, 1, "t", "does not increase");
  expectAutoError("inf.csv", "t,x,y,psi\n0,0,inf,0\n", 2, 3, "y", "non-finite");
  expectAutoError("header_only.csv", "t,x,y,psi\n", 0, 0, "", "no trajectory rows");
  const std::string missing = "/nonexistent/omniloc/e.tum";
  expectError([&] { readTrajectory(missing); }, missing, 0, 0, "", "no such file");
}

TEST(ByteOrderMark, IsSkippedAtTheStartOfEveryCsvTumAndYamlFile) {
  const CsvTable table =
      readCsv(testing::writeTempFile("bom.csv", std::string(kBom) + "t,x,y,psi\n0,1,2,3\n"));
  EXPECT_EQ(table.header.front(), "t");
  EXPECT_EQ(readTrajectory(
                testing::writeTempFile("bom_truth.csv", std::string(kBom) + "t,x,y,psi\n0,1,2,3\n"))
                .format,
            TrajectoryFormat::kCsv);
  // Before a comment, too: the comment must still be seen as one.
  const std::string tum =
      testing::writeTempFile("bom.tum", std::string(kBom) + "# t tx ty\n0 1 2 0 0 0 0 1\n");
  EXPECT_EQ(detectTrajectoryFormat(tum), TrajectoryFormat::kTum);
  EXPECT_EQ(readTum(tum).size(), 1u);
  const YAML::Node yaml =
      loadYamlFile(testing::writeTempFile("bom.yaml", std::string(kBom) + "a: 1\nb: 2\n"));
  ASSERT_TRUE(yaml["a"]);
  EXPECT_EQ(yaml["a"].as<int>(), 1);
  EXPECT_EQ(yaml.size(), 2u);
}

TEST(ByteOrderMark, IsDataAnywhereElse) {
  std::string line = std::string("t") + kBom;
  skipByteOrderMark(line);
  EXPECT_EQ(line, std::string("t") + kBom);
  const std::string path =
      testing::writeTempFile("bom_row.csv", std::string("t,x,y,psi\n") + kBom + "0,1,2,3\n");
  EXPECT_THROW(readCsv(path), InputError);
}

}  // namespace omniloc::io
