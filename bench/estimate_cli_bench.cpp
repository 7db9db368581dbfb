// `omniloc estimate`'s own path, in process: read the run (run.yaml, the config, the tracker
// table, the CSVs streamed), estimate, write estimate.csv; beside it the filter pass alone on the
// same samples already in memory, and the pieces of the difference. The run is the 60 s
// simulated fused run (odometry and gyro at 125 Hz, tracker at 30 Hz with the lab's table):
//   omniloc simulate --scenario circle --radius 1.75 --turns 1.1 --sensors odometry,gyro,tracker
// Target (issue 16): read-estimate-write at most 3x the filter pass. Process start-up is not in
// these numbers (docs/performance.md measures it apart).
// Run: build/release/bench/omniloc_bench --benchmark_filter=EstimateCli --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "omniloc/commands.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/io/run_directory.hpp"
#include "omniloc/io/sensor_files.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"

namespace {

using namespace omniloc;

/// Runs `f` with std::cerr discarded (the commands print their summaries there).
template <typename F>
auto quietly(F f) {
  std::ostringstream sink;
  std::streambuf* old = std::cerr.rdbuf(sink.rdbuf());
  struct Restore {
    std::streambuf* old;
    ~Restore() { std::cerr.rdbuf(old); }
  } restore{old};
  return f();
}

/// The fused run, simulated once per process into a temporary folder.
const std::string& fusedRun() {
  static const std::string dir = [] {
    const auto path = std::filesystem::temp_directory_path() /
                      ("omniloc_bench_fused_run_" + std::to_string(::getpid()));
    cli::SimulateOptions o;
    o.scenario = "circle";
    o.radius = 1.75;
    o.turns = 1.1;
    o.sensors = "odometry,gyro,tracker";
    o.out = path.string();
    o.force = true;
    if (quietly([&] { return cli::runSimulate(o); }) != 0) {
      throw std::runtime_error("bench: simulating the fused run failed");
    }
    return path.string();
  }();
  return dir;
}

cli::EstimateCliOptions estimateCommand() {
  cli::EstimateCliOptions o;
  o.run_dir = fusedRun();
  o.out = (std::filesystem::path(o.run_dir) / "estimate.csv").string();
  return o;
}

RunSamples samplesOf(const cli::EstimateSetup& setup) {
  RunSamples samples;
  samples.odometry = io::readOdometry(setup.files.odometry, setup.platform.moduleCount());
  samples.gyro = io::readGyro(setup.files.gyro);
  samples.tracker = io::readTracker(setup.files.tracker);
  return samples;
}

void BM_EstimateCliReadEstimateWrite(benchmark::State& state) {
  const cli::EstimateCliOptions o = estimateCommand();
  for (auto _ : state) {
    if (quietly([&] { return cli::runEstimate(o); }) != 0) {
      state.SkipWithError("omniloc estimate failed");
      break;
    }
  }
}
BENCHMARK(BM_EstimateCliReadEstimateWrite)->Unit(benchmark::kMillisecond);

/// The filter pass alone: the same replay on the samples in memory, rows kept in a vector.
void BM_EstimateCliFilterPass(benchmark::State& state) {
  const cli::EstimateSetup setup = quietly([] { return cli::prepareEstimate(estimateCommand()); });
  const RunSamples samples = samplesOf(setup);
  for (auto _ : state) {
    const EstimateResult result =
        estimateRun(setup.platform, samples, setup.calibration, setup.options);
    benchmark::DoNotOptimize(result.rows.data());
  }
  state.counters["rows"] = static_cast<double>(samples.odometry.size() + 1);
}
BENCHMARK(BM_EstimateCliFilterPass)->Unit(benchmark::kMillisecond);

/// The set-up: run.yaml, the config, the options and the tracker table (YAML).
void BM_EstimateCliSetup(benchmark::State& state) {
  const cli::EstimateCliOptions o = estimateCommand();
  for (auto _ : state) {
    benchmark::DoNotOptimize(quietly([&] { return cli::prepareEstimate(o); }));
  }
}
BENCHMARK(BM_EstimateCliSetup)->Unit(benchmark::kMillisecond);

/// The two YAML files the set-up reads: run.yaml (4 KB) and the tracker table (6.5 KB).
void BM_EstimateCliRunYaml(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(io::readRunInfo(fusedRun()));
  }
}
BENCHMARK(BM_EstimateCliRunYaml)->Unit(benchmark::kMillisecond);

void BM_EstimateCliTrackerTableYaml(benchmark::State& state) {
  const std::string path =
      (std::filesystem::path(fusedRun()) / "tracker_calibration.yaml").string();
  for (auto _ : state) {
    benchmark::DoNotOptimize(io::readTrackerCalibration(path));
  }
}
BENCHMARK(BM_EstimateCliTrackerTableYaml)->Unit(benchmark::kMillisecond);

/// The table from its file: the YAML and the calibration's own set-up (the inverse cell maps).
void BM_EstimateCliTrackerTable(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(cli::loadTrackerCalibration(fusedRun(), io::EstimatorConfig{}));
  }
}
BENCHMARK(BM_EstimateCliTrackerTable)->Unit(benchmark::kMillisecond);

/// Reading the three CSVs (1.7 MB, 17,400 rows) into vectors.
void BM_EstimateCliReadSamples(benchmark::State& state) {
  const cli::EstimateSetup setup = quietly([] { return cli::prepareEstimate(estimateCommand()); });
  for (auto _ : state) {
    benchmark::DoNotOptimize(samplesOf(setup));
  }
}
BENCHMARK(BM_EstimateCliReadSamples)->Unit(benchmark::kMillisecond);

/// Writing estimate.csv (7,680 rows of 10 numbers, 1.1 MB).
void BM_EstimateCliWriteEstimate(benchmark::State& state) {
  cli::EstimateSetup setup = quietly([] { return cli::prepareEstimate(estimateCommand()); });
  const EstimateResult result =
      estimateRun(setup.platform, samplesOf(setup), setup.calibration, setup.options);
  const std::string out = estimateCommand().out;
  for (auto _ : state) {
    io::writeEstimate(out, result.rows);
  }
}
BENCHMARK(BM_EstimateCliWriteEstimate)->Unit(benchmark::kMillisecond);

}  // namespace
