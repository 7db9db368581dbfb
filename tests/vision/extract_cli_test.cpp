// The image path end to end, driven as a user would: `omniloc simulate` renders the stereo
// demo's image pairs, `omniloc extract` turns them into stereo.csv, `omniloc estimate` and
// `omniloc evaluate` use it.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "apps/cli_json.hpp"
#include "apps/cli_support.hpp"
#include "omniloc/io/stereo_files.hpp"

namespace omniloc {
namespace {

namespace fs = std::filesystem;

using test::jsonNumber;

/// hypot(e_long, e_lat) of `estimate` against the run's truth [m].
double endError(const fs::path& run, const fs::path& estimate) {
  const test::CliResult r =
      test::runCli("evaluate " + run.string() + " " + estimate.string() + " --json");
  EXPECT_EQ(r.status, 0) << r.output;
  const std::string json = r.output.substr(std::min(r.output.find('{'), r.output.size()));
  return std::hypot(jsonNumber(json, "e_long"), jsonNumber(json, "e_lat"));
}

std::string fileText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The larger of the two images' distances between a reading and the truth [px].
double imageDistance(const StereoPixels& a, const StereoPixels& b) {
  return std::max(std::hypot(a.u_left - b.u_left, a.v_left - b.v_left),
                  std::hypot(a.u_right - b.u_right, a.v_right - b.v_right));
}

double squaredError(const StereoPixels& a, const StereoPixels& b) {
  return std::pow(a.u_left - b.u_left, 2) + std::pow(a.v_left - b.v_left, 2) +
         std::pow(a.u_right - b.u_right, 2) + std::pow(a.v_right - b.v_right, 2);
}

std::map<std::int64_t, std::vector<StereoReading>> byFrame(const std::vector<StereoReading>& all) {
  std::map<std::int64_t, std::vector<StereoReading>> frames;
  for (const StereoReading& r : all) {
    frames[r.frame].push_back(r);
  }
  return frames;
}

TEST(ExtractCli, ImagesOfTheStereoDemoGiveTheSimulatorsReadingsAndItsEstimate) {
  const fs::path run = test::scratchFolder("extract_stereo_demo");
  const test::CliResult simulated = test::runCli(
      "simulate --scenario stereo-demo --sensors odometry,gyro,stereo,images --seed 3 --out " +
      run.string());
  ASSERT_EQ(simulated.status, 0) << simulated.output;

  // The estimate from the simulator's readings (stereo_truth.csv with the camera's pixel noise
  // model), for the record.
  const test::CliResult from_simulator =
      test::runCli("estimate " + run.string() + " --sensors odometry,gyro,stereo --out " +
                   (run / "estimate_simulated.csv").string());
  ASSERT_EQ(from_simulator.status, 0) << from_simulator.output;
  const double end_error_simulated = endError(run, run / "estimate_simulated.csv");
  fs::copy_file(run / "stereo.csv", run / "stereo_simulated.csv");

  const auto start = std::chrono::steady_clock::now();
  const test::CliResult extracted = test::runCli("extract " + run.string());
  const double extract_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(extracted.status, 0) << extracted.output;

  // stereo.csv now holds what the images show, unidentified, in the frames the truth has.
  const std::vector<StereoReading> readings = io::readStereoReadings((run / "stereo.csv").string());
  const std::vector<StereoReading> truth =
      io::readStereoReadings((run / "stereo_truth.csv").string());
  ASSERT_GT(truth.size(), 500u);
  std::map<std::int64_t, double> frame_time;
  for (const io::StereoFrameFiles& f : io::readStereoFrames((run / "stereo_frames.csv").string())) {
    frame_time[f.frame] = f.t_s;
  }
  for (const StereoReading& r : readings) {
    EXPECT_EQ(r.landmark_id, -1) << "frame " << r.frame;
    ASSERT_TRUE(frame_time.count(r.frame)) << "frame " << r.frame;
    EXPECT_EQ(r.t_s, frame_time[r.frame]) << "frame " << r.frame;
  }
  const auto readings_by_frame = byFrame(readings);
  const auto truth_by_frame = byFrame(truth);
  std::set<std::int64_t> frames_read, frames_true;
  for (const auto& [frame, rows] : readings_by_frame) {
    frames_read.insert(frame);
  }
  for (const auto& [frame, rows] : truth_by_frame) {
    frames_true.insert(frame);
  }
  EXPECT_EQ(frames_read, frames_true);

  // Each truth reading is found within 1 px in both images; no reading is far from all of them
  // (a false reading: stereo_truth.csv lists every disk wholly inside both images and seen
  // within 75 deg of its normal, more than extraction can find).
  int matched = 0, coordinates = 0, unexplained = 0;
  double sum_squared_px2 = 0.0, worst_px = 0.0;
  const std::vector<StereoReading> none;
  const auto inFrame = [&none](const auto& by_frame, std::int64_t frame) -> const auto& {
    const auto it = by_frame.find(frame);
    return it == by_frame.end() ? none : it->second;
  };
  for (const StereoReading& t : truth) {
    double best = 1e9;
    const StereoReading* nearest = nullptr;
    for (const StereoReading& r : inFrame(readings_by_frame, t.frame)) {
      if (imageDistance(r.pixels, t.pixels) < best) {
        best = imageDistance(r.pixels, t.pixels);
        nearest = &r;
      }
    }
    if (nearest != nullptr && best <= 1.0) {
      ++matched;
      coordinates += 4;
      sum_squared_px2 += squaredError(nearest->pixels, t.pixels);
      worst_px = std::max(worst_px, best);
    }
  }
  for (const StereoReading& r : readings) {
    bool explained = false;
    for (const StereoReading& t : inFrame(truth_by_frame, r.frame)) {
      explained = explained || imageDistance(r.pixels, t.pixels) <= 1.0;
    }
    unexplained += explained ? 0 : 1;
  }
  const double rms_px = std::sqrt(sum_squared_px2 / std::max(coordinates, 1));

  // The estimate from the extracted readings, which the estimator associates itself.
  const test::CliResult estimated =
      test::runCli("estimate " + run.string() + " --sensors odometry,gyro,stereo --out " +
                   (run / "estimate.csv").string());
  ASSERT_EQ(estimated.status, 0) << estimated.output;
  const double end_error = endError(run, run / "estimate.csv");

  std::printf(
      "[ extract  ] %zu frames in %.2f s; %d of %zu truth readings within 1 px (%.2f %%), RMS "
      "%.4f px, worst %.3f px, %d unexplained; end error %.4f m (simulator's readings: %.4f "
      "m)\n",
      frame_time.size(), extract_s, matched, truth.size(),
      100.0 * matched / static_cast<double>(truth.size()), rms_px, worst_px, unexplained, end_error,
      end_error_simulated);
  // Measured: 538 of 540 (99.6 %). The two left are disks whose edge lies within the
  // extraction's 5 px reach of the image border: stereo_truth.csv counts a disk wholly inside
  // the image, extraction rejects a blob that close as possibly cut.
  EXPECT_GE(matched, 0.99 * static_cast<double>(truth.size()));
  // Measured: 0.021 px. The bound keeps room for platforms' rounding and still catches what the
  // extraction got wrong before: the centroid of a disk's ellipse read for its centre, and disk
  // 3 pulled towards the corner (0.19-0.22 px).
  EXPECT_LE(rms_px, 0.05);
  EXPECT_EQ(unexplained, 0);
  // Measured: 8.3 mm (7.2 mm from the simulator's readings; 44 mm without the camera). Twice
  // that: a margin for rounding and for changes elsewhere in the estimator, which still tells
  // a working camera from none.
  EXPECT_LE(end_error, 0.016);
}

TEST(ExtractCli, DamagedImageIsNamedAndStereoCsvIsKept) {
  const fs::path run = test::scratchFolder("extract_damaged_image");
  // A few frames suffice here.
  const test::CliResult simulated = test::runCli(
      "simulate --scenario stereo-demo --sensors odometry,gyro,stereo,images "
      "--seed 4 --set stereo.rate=0.25 --out " +
      run.string());
  ASSERT_EQ(simulated.status, 0) << simulated.output;
  const fs::path image = run / "images" / "left_000003.png";
  ASSERT_TRUE(fs::exists(image));
  fs::resize_file(image, fs::file_size(image) / 2);
  const std::string before = fileText(run / "stereo.csv");

  const test::CliResult r = test::runCli("extract " + run.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(image.string()), std::string::npos) << r.output;
  EXPECT_EQ(fileText(run / "stereo.csv"), before) << "no stereo.csv written half way";
}

}  // namespace
}  // namespace omniloc
