// `omniloc estimate` streams: its memory does not grow with the run. Global operator new is
// counted, so this lives in a binary of its own.

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <new>
#include <sstream>

#include "omniloc/commands.hpp"
#include "omniloc/io/sensor_files.hpp"
#include "support/counted_allocations.hpp"
#include "support/temp_path.hpp"

using omniloc::testing::g_allocations;

namespace omniloc {

namespace {

/// A fused circle run of `turns` turns (odometry, gyro, tracker with its table).
std::string simulatedRun(double turns) {
  const auto dir = omniloc::testing::tempPath("streaming_" + std::to_string(::getpid()) + "_" +
                                              std::to_string(static_cast<int>(turns * 10)));
  cli::SimulateOptions o;
  o.scenario = "circle";
  o.radius = 1.0;
  o.turns = turns;
  o.sensors = "odometry,gyro,tracker";
  o.out = dir.string();
  o.force = true;
  std::ostringstream quiet;
  std::streambuf* old = std::cerr.rdbuf(quiet.rdbuf());
  const int status = cli::runSimulate(o);
  std::cerr.rdbuf(old);
  EXPECT_EQ(status, 0);
  return dir.string();
}

struct Streamed {
  long allocations = 0;
  std::size_t rows = 0;
};

/// Allocations in the replay alone (set-up done before): reading, estimating, writing.
Streamed streamedEstimate(const std::string& run_dir) {
  cli::EstimateCliOptions o;
  o.run_dir = run_dir;
  o.out = (std::filesystem::path(run_dir) / "estimate.csv").string();
  cli::EstimateSetup setup = cli::prepareEstimate(o);
  io::EstimateWriter out(o.out, setup.format);
  const long before = g_allocations.load();
  const StreamedEstimate result =
      estimateRunFiles(setup.platform, setup.files, setup.landmarks, setup.stereo,
                       std::move(setup.calibration), setup.options, out);
  const long allocations = g_allocations.load() - before;
  out.commit();
  return {allocations, result.rows};
}

}  // namespace

TEST(StreamingReplay, MemoryDoesNotGrowWithTheRun) {
  const Streamed short_run = streamedEstimate(simulatedRun(0.5));
  const Streamed long_run = streamedEstimate(simulatedRun(4.0));
  ASSERT_GT(long_run.rows, 2 * short_run.rows);
  // The same fixed set-up (the estimator, the readers' buffers), whatever the number of rows.
  EXPECT_EQ(long_run.allocations, short_run.allocations);
  EXPECT_LT(long_run.allocations, 100);
}

TEST(StreamingReplay, WritesExactlyTheRowsOfTheInMemoryReplay) {
  const std::string run = simulatedRun(0.5);
  streamedEstimate(run);
  cli::EstimateCliOptions o;
  o.run_dir = run;
  const cli::EstimateSetup setup = cli::prepareEstimate(o);
  RunSamples samples;
  samples.odometry = io::readOdometry(setup.files.odometry, setup.platform.moduleCount());
  samples.gyro = io::readGyro(setup.files.gyro);
  samples.tracker = io::readTracker(setup.files.tracker);
  const EstimateResult memory =
      estimateRun(setup.platform, samples, setup.calibration, setup.options);
  const std::vector<EstimateRow> file =
      io::readEstimate((std::filesystem::path(run) / "estimate.csv").string());
  ASSERT_EQ(file.size(), memory.rows.size());
  for (std::size_t k = 0; k < file.size(); ++k) {
    ASSERT_EQ(file[k].t_s, memory.rows[k].t_s) << k;
    ASSERT_EQ(file[k].T_world_platform.x(), memory.rows[k].T_world_platform.x()) << k;
    ASSERT_EQ(file[k].T_world_platform.heading(), memory.rows[k].T_world_platform.heading()) << k;
    ASSERT_EQ(file[k].covariance, memory.rows[k].covariance) << k;
  }
}

}  // namespace omniloc
