#include "omniloc/io/dataset_import.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "omniloc/io/input_error.hpp"
#include "omniloc/io/landmark_files.hpp"
#include "support/temp_path.hpp"

namespace omniloc::io {

namespace {

namespace fs = std::filesystem;

#ifndef OMNILOC_SHARED_DATA_DIR
#define OMNILOC_SHARED_DATA_DIR ""
#endif

fs::path sharedData(const std::string& name) {
  return fs::path(OMNILOC_SHARED_DATA_DIR) / name;
}

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The 4 '#' lines every MRCLAM file starts with, then `rows`.
void writeDat(const fs::path& path, const std::string& rows) {
  std::ofstream(path) << "# UTIAS Multi-Robot Cooperative Localization and Mapping Dataset\n"
                         "# produced by the test\n# Data Format:\n# columns\n"
                      << rows;
}

/// A small MRCLAM data set in the real files' layout: robot 1 sees landmark 6 (barcode 63),
/// robot 2 (barcode 14) and barcode 43, which Barcodes.dat does not have; subject 7 (barcode 81)
/// is in Barcodes.dat but not in the landmark file.
std::map<std::string, std::string> smallMrclam() {
  return {
      {"Barcodes.dat", "  1 \t   5\n  2 \t  14\n  6 \t  63\n  7 \t  81\n"},
      {"Landmark_Groundtruth.dat",
       "  6 \t 0.58831396 \t -4.28264845 \t 0.00004570 \t 0.00027395\n"},
      {"Robot1_Odometry.dat",
       "1248444187.156 \t  0.086 \t -0.398\n1248444187.186 \t  0.086 \t -0.398\n"
       "1248444187.186 \t  0.050 \t  0.100\n1248444187.207 \t  0.000 \t  0.000\n"},
      {"Robot1_Measurement.dat",
       "1248444187.160 \t  63 \t  3.787 \t -0.257\n1248444187.160 \t  14 \t  6.758 \t -0.005\n"
       "1248444187.190 \t  43 \t  6.600 \t -0.022\n1248444187.190 \t  81 \t  6.626 \t  0.002\n"},
      {"Robot1_Groundtruth.dat",
       "1248444187.150 \t 1.0 \t -3.0 \t 2.0\n1248444187.170 \t 1.1 \t -3.0 \t 2.2\n"
       "1248444187.210 \t 1.2 \t -3.0 \t 2.4\n"},
      // Another robot's file: its first time is the data set's time origin.
      {"Robot2_Groundtruth.dat", "1248444187.100 \t 0.0 \t 0.0 \t 0.0\n"},
  };
}

fs::path writeMrclam(const std::string& name, const std::map<std::string, std::string>& files) {
  const fs::path dir = testing::freshTempFolder(name);
  for (const auto& [file, rows] : files) {
    writeDat(dir / file, rows);
  }
  return dir;
}

/// A small LITW directory in the layout of the derived CSVs.
std::map<std::string, std::string> smallLitw() {
  return {
      {"litw_odometry.csv", "t_s,v_mps,omega_radps\n0,0.1,0.01\n0.1,0.1,0.02\n0.2,0.1,0.03\n"},
      {"litw_measurements.csv",
       "t_s,landmark_id,range_m,bearing_rad\n0,1,1.5,0.1\n0,2,2.5,-0.1\n0.1,18,1.0,0.0\n"},
      {"litw_landmarks.csv", "landmark_id,x_m,y_m\n1,5.36,0.67\n2,5.67,-0.98\n"},
      {"litw_groundtruth.csv",
       "t_s,x_m,y_m,theta_rad,valid\n0,3.0,0.07,-2.9,1\n0.1,3.1,0.07,-2.9,0\n0.2,3.2,0.07,-2.9,"
       "1\n"},
      {"litw_params.csv",
       "name,value\nd,0.2190162668\nr_var,0.0009\nb_var,0.0004\nv_var,0.0044\nom_var,0.0082\n"},
  };
}

fs::path writeLitw(const std::string& name, const std::map<std::string, std::string>& files) {
  const fs::path dir = testing::freshTempFolder(name);
  for (const auto& [file, text] : files) {
    std::ofstream(dir / file) << text;
  }
  return dir;
}

/// Expects `import` to fail with a message that names `where` (FILE:LINE[:COLUMN]) and `what`.
template <typename Import>
void expectError(Import import, const std::string& where, const std::string& what) {
  try {
    import();
    FAIL() << "expected an error at " << where;
  } catch (const std::exception& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(where), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  }
}

}  // namespace

TEST(DatasetImport, MrclamRobot4MatchesTheReadme) {
  const fs::path dataset = sharedData("mrclam/MRCLAM_Dataset6");
  if (!fs::exists(dataset)) {
    GTEST_SKIP() << dataset << " is not there";
  }
  const ImportedRun run = importMrclam(dataset.string(), 4);
  const ImportReport& r = run.report;
  // Counted with awk over Robot4_*.dat: 52916 odometry rows, 10 of them at the time of the next;
  // 2399 sightings, 373 of robots, 3 of barcode 50; 61714 poses.
  EXPECT_EQ(r.twist_rows, 52906u);
  EXPECT_EQ(r.twist_same_time_dropped, 10u);
  EXPECT_EQ(r.landmarks, 15u);
  EXPECT_EQ(r.observations, 2023u);
  EXPECT_EQ(r.dropped_robot_sightings, 373u);
  EXPECT_EQ(r.dropped_unknown_barcodes, 3u);
  EXPECT_EQ(r.dropped_unmapped_landmarks, 0u);
  EXPECT_EQ(r.groundtruth_rows, 61714u);
  // One origin for the data set: robots 1, 2, 3 and 5 start their truth at .103, robot 4 at .118.
  EXPECT_EQ(r.time_origin_s, 1248444175.103);
  EXPECT_EQ(run.groundtruth.front().t_s, 0.015);
  EXPECT_EQ(run.info.twist->latency_s, 0.2246);
  EXPECT_EQ(run.info.landmark_sensor->range_std_m, 0.0421);
  EXPECT_EQ(run.info.landmark_sensor->delay_s, 0.04);
  EXPECT_FALSE(run.info.initial_pose_known);  // the estimator finds it from the landmarks

  const fs::path out = testing::freshTempFolder("mrclam4");
  writeImportedRun(out.string(), run);
  const RunInfo info = readRunInfo(out.string());
  EXPECT_EQ(info.odometry, "twist");
  EXPECT_EQ(info.sensors, (std::vector<std::string>{"twist", "landmarks"}));
  EXPECT_EQ(info.extra["import"]["robot"].as<int>(), 4);
  EXPECT_EQ(info.extra["import"]["dropped_robot_sightings"].as<int>(), 373);
  EXPECT_EQ(info.extra["import"]["time_origin_s"].as<std::string>(), "1248444175.103");
  EXPECT_EQ(readTwist((out / "twist.csv").string()).size(), 52906u);
  EXPECT_EQ(readLandmarkObservations((out / "landmark_obs.csv").string()).size(), 2023u);
  EXPECT_EQ(readLandmarkMap((out / "landmarks.csv").string()).size(), 15u);
  EXPECT_EQ(readGroundtruth((out / "groundtruth.csv").string()).size(), 61714u);
  // Times are exact decimal differences: 1248444191.043 - 1248444175.103.
  EXPECT_NE(readText(out / "twist.csv").find("\n15.94,"), std::string::npos);
}

TEST(DatasetImport, LostInTheWoodsMatchesTheReadme) {
  const fs::path dataset = sharedData("utias-lost-in-the-woods");
  if (!fs::exists(dataset)) {
    GTEST_SKIP() << dataset << " is not there";
  }
  const ImportedRun run = importLostInTheWoods(dataset.string());
  const ImportReport& r = run.report;
  EXPECT_EQ(r.twist_rows, 12609u);
  EXPECT_EQ(r.landmarks, 17u);
  EXPECT_EQ(r.observations, 61086u);
  EXPECT_EQ(r.dropped_unmapped_landmarks, 0u);
  EXPECT_EQ(r.dropped_invalid_truth, 331u);
  EXPECT_EQ(r.groundtruth_rows, 12609u - 331u);
  const RangeBearingSensor& laser = *run.info.landmark_sensor;
  EXPECT_EQ(laser.T_platform_sensor.x(), 0.2190162668);
  EXPECT_EQ(laser.range_std_m, std::sqrt(0.000900360036));
  EXPECT_EQ(laser.bearing_std_rad, std::sqrt(0.000671431744));
  EXPECT_EQ(run.info.twist->scale_angular, 0.953);
  // The data set's own v_var and om_var per 10 Hz sample, per metre at the log's mean speed.
  EXPECT_NEAR(run.info.twist->noise.variance_long_m2_per_m, 4.42e-3 * 0.1 / 0.2711, 2e-5);
  EXPECT_NEAR(run.info.twist->noise.variance_heading_per_m, 8.2e-3 * 0.1 / 0.2711, 3e-5);
  EXPECT_EQ(laser.delay_s, 0.065);
  EXPECT_FALSE(run.info.initial_pose_known);  // only the motion capture knows it

  const fs::path out = testing::freshTempFolder("litw");
  writeImportedRun(out.string(), run);
  const RunInfo info = readRunInfo(out.string());
  EXPECT_EQ(info.landmark_sensor->range_std_m, laser.range_std_m);
  EXPECT_EQ(info.extra["import"]["dropped_invalid_truth"].as<int>(), 331);
  EXPECT_EQ(readLandmarkObservations((out / "landmark_obs.csv").string()).size(), 61086u);
}

TEST(DatasetImport, SmallMrclamCountsEveryDroppedSighting) {
  const fs::path dir = writeMrclam("small", smallMrclam());
  const ImportedRun run = importMrclam(dir.string(), 1);
  const ImportReport& r = run.report;
  EXPECT_EQ(r.time_origin_s, 1248444187.1);  // robot 2's first time
  ASSERT_EQ(run.twist.size(), 3u);
  EXPECT_EQ(r.twist_same_time_dropped, 1u);
  EXPECT_EQ(run.twist[0].t_s, 0.056);
  EXPECT_EQ(run.twist[1].vx_mps, 0.05);  // the later of the two rows at .186 holds
  EXPECT_EQ(run.twist[1].vy_mps, 0.0);
  ASSERT_EQ(run.observations.size(), 1u);
  EXPECT_EQ(run.observations[0].id, 6);
  EXPECT_EQ(run.observations[0].range_m, 3.787);
  EXPECT_EQ(r.dropped_robot_sightings, 1u);
  EXPECT_EQ(r.dropped_unknown_barcodes, 1u);
  EXPECT_EQ(r.dropped_unmapped_landmarks, 1u);
  EXPECT_EQ(run.groundtruth.size(), 3u);
  EXPECT_FALSE(run.info.initial_pose_known);
  const std::string summary = importSummary(r);
  EXPECT_NE(summary.find("dropped 1 of robots, 1 with unknown barcodes, 1 of landmarks not in"),
            std::string::npos)
      << summary;
}

TEST(DatasetImport, DamagedMrclamFilesNameFileAndLine) {
  const auto damaged = [](const std::string& name, const std::string& file,
                          const std::string& rows) {
    std::map<std::string, std::string> files = smallMrclam();
    files[file] = rows;
    return writeMrclam(name, files);
  };
  fs::path dir = damaged("short", "Robot1_Odometry.dat", "1248444187.156 \t 0.086\n");
  expectError([&] { importMrclam(dir.string(), 1); },
              (dir / "Robot1_Odometry.dat").string() + ":5:3", "missing");
  dir = damaged("number", "Robot1_Measurement.dat", "1248444187.160 \t 63 \t 3.7x7 \t 0.1\n");
  expectError([&] { importMrclam(dir.string(), 1); },
              (dir / "Robot1_Measurement.dat").string() + ":5:3", "expected a number");
  dir = damaged("nan", "Robot1_Groundtruth.dat", "1248444187.150 \t 1.0 \t nan \t 2.0\n");
  expectError([&] { importMrclam(dir.string(), 1); },
              (dir / "Robot1_Groundtruth.dat").string() + ":5:3", "non-finite");
  dir = damaged("backwards", "Robot1_Odometry.dat",
                "1248444187.156 \t 0.086 \t -0.398\n1248444187.150 \t 0.086 \t -0.398\n");
  expectError([&] { importMrclam(dir.string(), 1); },
              (dir / "Robot1_Odometry.dat").string() + ":6:1", "goes backwards");
  dir = damaged("barcode", "Robot1_Measurement.dat", "1248444187.160 \t 6.5 \t 3.7 \t 0.1\n");
  expectError([&] { importMrclam(dir.string(), 1); },
              (dir / "Robot1_Measurement.dat").string() + ":5:2", "integer");
  dir = damaged("duplicate", "Landmark_Groundtruth.dat", "6 1 2 0 0\n6 1 2 0 0\n");
  expectError([&] { importMrclam(dir.string(), 1); },
              (dir / "Landmark_Groundtruth.dat").string() + ":6:1", "appears twice");

  dir = writeMrclam("missing", smallMrclam());
  fs::remove(dir / "Robot1_Groundtruth.dat");
  expectError([&] { importMrclam(dir.string(), 1); }, (dir / "Robot1_Groundtruth.dat").string(),
              "no such file");
  expectError([&] { importMrclam(dir.string(), 6); }, "--robot", "1 to 5, got 6");
}

TEST(DatasetImport, SmallAndDamagedLitw) {
  const fs::path dir = writeLitw("small", smallLitw());
  const ImportedRun run = importLostInTheWoods(dir.string());
  EXPECT_EQ(run.report.observations, 2u);
  EXPECT_EQ(run.report.dropped_unmapped_landmarks, 1u);  // landmark 18
  EXPECT_EQ(run.report.dropped_invalid_truth, 1u);
  EXPECT_EQ(run.groundtruth.size(), 2u);
  EXPECT_EQ(run.info.landmark_sensor->range_std_m, std::sqrt(0.0009));

  const auto damaged = [](const std::string& name, const std::string& file,
                          const std::string& text) {
    std::map<std::string, std::string> files = smallLitw();
    files[file] = text;
    return writeLitw(name, files);
  };
  fs::path bad = damaged("short", "litw_odometry.csv", "t_s,v_mps,omega_radps\n0,0.1\n");
  expectError([&] { importLostInTheWoods(bad.string()); },
              (bad / "litw_odometry.csv").string() + ":2:3", "missing");
  bad = damaged("inf", "litw_measurements.csv", "t_s,landmark_id,range_m,bearing_rad\n0,1,inf,0\n");
  expectError([&] { importLostInTheWoods(bad.string()); },
              (bad / "litw_measurements.csv").string() + ":2:3", "non-finite");
  bad = damaged("valid", "litw_groundtruth.csv", "t_s,x_m,y_m,theta_rad,valid\n0,1,2,3,2\n");
  expectError([&] { importLostInTheWoods(bad.string()); },
              (bad / "litw_groundtruth.csv").string() + ":2:5", "expected 0 or 1");
  bad = damaged("params", "litw_params.csv", "name,value\nd,0.2\nr_var,0.0009\n");
  expectError([&] { importLostInTheWoods(bad.string()); }, (bad / "litw_params.csv").string(),
              "no row 'b_var'");
  bad = damaged("backwards", "litw_measurements.csv",
                "t_s,landmark_id,range_m,bearing_rad\n0.1,1,1,0\n0,1,1,0\n");
  expectError([&] { importLostInTheWoods(bad.string()); },
              (bad / "litw_measurements.csv").string() + ":3:1", "goes backwards");
}

}  // namespace omniloc::io
