// The stereo camera's 60 s workload through the Estimator (thesis Chapter 5, image processing
// excluded): 7,501 odometry and 7,501 gyro samples at 125 Hz and 120 stereo frames (2 Hz) of 5
// landmark readings each, through the augmented filter (5.9, the default) and through the map
// filter. The yardstick, in the same binary: BM_FusionWorkload60s's pose-only workload (7,500
// odometry, 7,500 gyro and 1,800 tracker events, bench/fusion_bench.cpp) plus 120 x 5 landmark
// updates of a fixed-size 13-state EKF (BM_FixedSizeEkf13LandmarkUpdate's).
// Run: build/release/bench/omniloc_bench --benchmark_filter='Stereo' --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true
//
// The samples come from the simulator: the stereo demo's start (facing the corner where the
// landmark walls meet), its IWC wheels with the thesis's systematic errors, gyro, camera (the
// fitted head of a simulated run, frames 0.1 s late) and surveyed map. Its motion is not the
// demo's: the demo sees all five landmarks at rest and for only 2.5 s of its motion (its first
// crab leg loses two within 0.3 m, its full turns all of them), so the legs here are small crab
// moves and turns of 0.08 rad around the start, during which all five stay in every frame
// (checked when the workload is built).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "ekf13_yardstick.hpp"
#include "fusion_workload.hpp"
#include "omniloc/estimator/estimator.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/sim/camera_pattern.hpp"

namespace {

using namespace omniloc;
using namespace omniloc::bench;

constexpr double kDuration_s = 60.0;
constexpr std::size_t kFrames = 120;
constexpr std::size_t kReadingsPerFrame = 5;

/// Crab moves of 0.3-0.6 m and turns of 0.08 rad at the demo's speeds, repeated past 60 s.
MotionPlan workloadPlan() {
  constexpr double kSpeed = 0.25;        // m/s, as the demo
  constexpr double kAcceleration = 0.4;  // m/s^2
  std::vector<MotionLeg> legs;
  while (MotionPlan(legs, 0.0, 0.0).duration() < kDuration_s) {
    legs.push_back(crabLeg(0.6, kPi, kSpeed, kAcceleration));         // back, away from the corner
    legs.push_back(crabLeg(0.3, 0.5 * kPi, kSpeed, kAcceleration));   // left
    legs.push_back({{}, 0.08, 0.3, 0.6});                             // a small turn on the spot
    legs.push_back(crabLeg(0.6, -0.5 * kPi, kSpeed, kAcceleration));  // right
    legs.push_back({{}, -0.08, 0.3, 0.6});
    legs.push_back(crabLeg(0.3, 0.5 * kPi, kSpeed, kAcceleration));  // left
    legs.push_back(crabLeg(0.6, 0.0, kSpeed, kAcceleration));        // forward, to the start
  }
  return MotionPlan(std::move(legs), 0.0, 0.0);
}

/// The samples of the workload, each kind in its own vector, and the events that name them in
/// arrival order (as estimateRun merges a run: at equal times gyro, odometry, then stereo).
struct StereoWorkload {
  struct Event {
    enum Kind : std::uint32_t { kGyro, kOdometry, kStereoFrame } kind;
    std::uint32_t index;  ///< into the kind's vector (a frame: its first reading)
    std::uint32_t count;  ///< a frame's readings
  };
  std::vector<Event> events;
  std::vector<OdometrySample> odometry;
  std::vector<GyroSample> gyro;
  std::vector<StereoReading> stereo;  ///< a frame's readings consecutive
  Platform platform;
  StereoCamera camera;  ///< as run.yaml gives it: the true head, its lens maps fitted
  LandmarkMap map;      ///< as surveyed
  Pose2 start;
  double drift_radps = 0.0;  ///< the true drift (what a standstill before would measure)
};

StereoWorkload makeStereoWorkload() {
  using Event = StereoWorkload::Event;
  SimulatorConfig config;
  config.seed = 1;
  config.simulate_gyro = true;
  config.simulate_stereo = true;
  ScenarioSpec demo;
  demo.kind = "stereo-demo";
  config.T_world_platform_start = scenarioStart(demo);
  config.validate();
  const SimulatedRun run = simulate(config, workloadPlan());
  const std::vector<GyroSample> gyro = simulateGyro(config, run.groundtruth);
  const SimulatedStereo stereo =
      simulateStereo(config.stereo, config.stereo_scene, run.groundtruth, config.seed, true);
  const CameraPatternRecording pattern =
      simulateCameraPattern(config.stereo.camera, defaultCameraPattern(), 100,
                            config.stereo.pixel_noise_std_px, config.seed);

  StereoWorkload w;
  w.platform = config.platform;
  w.camera = runCamera(config.stereo, pattern);
  w.map = stereo.surveyed_map;
  w.start = config.T_world_platform_start;
  w.drift_radps = config.gyro.drift_radps;
  constexpr double kEnd_s = kDuration_s + 1e-9;
  for (const OdometrySample& s : run.odometry) {
    if (s.t_s <= kEnd_s) {
      w.odometry.push_back(s);
    }
  }
  for (const GyroSample& s : gyro) {
    if (s.t_s <= kEnd_s) {
      w.gyro.push_back(s);
    }
  }
  for (const StereoReading& r : stereo.readings) {
    if (r.t_s <= kEnd_s) {
      w.stereo.push_back(r);
    }
  }
  // The frames, checked: 120 of five readings each.
  std::vector<Event> frames;
  for (std::size_t i = 0; i < w.stereo.size();) {
    std::size_t j = i;
    while (j < w.stereo.size() && w.stereo[j].frame == w.stereo[i].frame) {
      ++j;
    }
    if (j - i != kReadingsPerFrame) {
      throw std::runtime_error("stereo workload: frame " + std::to_string(w.stereo[i].frame) +
                               " sees " + std::to_string(j - i) + " landmarks, not 5");
    }
    frames.push_back(
        {Event::kStereoFrame, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j - i)});
    i = j;
  }
  if (frames.size() != kFrames || w.odometry.size() != 7501 || w.gyro.size() != 7501) {
    throw std::runtime_error("stereo workload: " + std::to_string(frames.size()) + " frames, " +
                             std::to_string(w.odometry.size()) + " odometry samples");
  }
  // Arrival order: merge by time, gyro before odometry before a frame at equal times.
  std::size_t g = 0;
  std::size_t o = 0;
  std::size_t f = 0;
  const double never = std::numeric_limits<double>::infinity();
  while (g < w.gyro.size() || o < w.odometry.size() || f < frames.size()) {
    const double tg = g < w.gyro.size() ? w.gyro[g].t_s : never;
    const double to = o < w.odometry.size() ? w.odometry[o].t_s : never;
    const double tf = f < frames.size() ? w.stereo[frames[f].index].t_s : never;
    if (tg <= to && tg <= tf) {
      w.events.push_back({Event::kGyro, static_cast<std::uint32_t>(g++), 1});
    } else if (to <= tf) {
      w.events.push_back({Event::kOdometry, static_cast<std::uint32_t>(o++), 1});
    } else {
      w.events.push_back(frames[f++]);
    }
  }
  return w;
}

const StereoWorkload& stereoWorkload() {
  static const StereoWorkload w = makeStereoWorkload();
  return w;
}

/// The CLI's settings for such a run (odometry, gyro, stereo; no tracker), the drift known.
FusionSettings stereoSettings(const StereoWorkload& w, StereoLandmarkFilter filter) {
  FusionSettings f;
  f.use_tracker = false;
  f.drift_from_standstill = false;
  f.gyro.drift_radps = w.drift_radps;
  f.stereo.use = true;
  f.stereo.camera = w.camera;
  f.stereo.map = w.map;
  f.stereo.filter = filter;
  return f;
}

/// One pass: the Estimator constructed and fed every sample (LSQ, as the yardstick's).
/// Not inlined, so that callgrind can count it alone (--toggle-collect='*stereoWorkloadPass*').
[[gnu::noinline]] EstimatorCounters stereoWorkloadPass(const StereoWorkload& w,
                                                       const FusionSettings& settings) {
  Estimator e(OdometryModel(w.platform, KinematicsMethod::kLeastSquares, {}), settings,
              std::nullopt, w.start);
  for (const StereoWorkload::Event& ev : w.events) {
    switch (ev.kind) {
      case StereoWorkload::Event::kGyro:
        e.addGyro(w.gyro[ev.index]);
        break;
      case StereoWorkload::Event::kOdometry:
        e.addOdometry(w.odometry[ev.index]);
        break;
      case StereoWorkload::Event::kStereoFrame:
        e.addStereoFrame(&w.stereo[ev.index], ev.count);
        break;
    }
  }
  benchmark::DoNotOptimize(e.pose());
  return e.counters();
}

void BM_StereoWorkload60s(benchmark::State& state, StereoLandmarkFilter filter) {
  const StereoWorkload& w = stereoWorkload();
  const FusionSettings settings = stereoSettings(w, filter);
  EstimatorCounters counters;
  for (auto _ : state) {
    counters = stereoWorkloadPass(w, settings);
    benchmark::DoNotOptimize(counters);
  }
  const MeasurementCounters& c = counters.of(AbsoluteSensor::kStereo);
  state.counters["readings"] = static_cast<double>(w.stereo.size());
  state.counters["applied"] = static_cast<double>(c.applied);
  state.counters["entered"] = static_cast<double>(c.entered);
  state.counters["gated"] = static_cast<double>(c.gated);
  state.counters["events"] = static_cast<double>(w.events.size());
}
BENCHMARK_CAPTURE(BM_StereoWorkload60s, augmented, StereoLandmarkFilter::kAugmented)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StereoWorkload60s, map, StereoLandmarkFilter::kMap)
    ->Unit(benchmark::kMicrosecond);

/// The yardstick's pass: BM_FusionWorkload60s/delay_ms:0 (fed the same way), then 600 landmark
/// updates of the fixed-size 13-state EKF (BM_FixedSizeEkf13LandmarkUpdate's).
[[gnu::noinline]] double stereoYardstickPass(const Workload& w, const TrackerCalibration& table,
                                             const FixedSizeEkf13::Matrix13d& P0) {
  Estimator e = fusionEstimator(0.0, table);
  for (const Workload::Event& ev : w.events) {
    feed(e, w, ev);
  }
  benchmark::DoNotOptimize(e.pose());
  FixedSizeEkf13 ekf(P0);
  for (std::size_t k = 0; k < kFrames * kReadingsPerFrame; ++k) {
    ekf.landmarkUpdate();
  }
  return ekf.state()(3) + e.pose().x();
}

void BM_StereoYardstick(benchmark::State& state) {
  const Workload w(0.0);
  const TrackerCalibration table(flatGrid(), 0.01);
  const FixedSizeEkf13::Matrix13d P0 = FixedSizeEkf13::denseCovariance();
  for (auto _ : state) {
    benchmark::DoNotOptimize(stereoYardstickPass(w, table, P0));
  }
  state.counters["events"] = static_cast<double>(w.events.size());
}
BENCHMARK(BM_StereoYardstick)->Unit(benchmark::kMicrosecond);

}  // namespace
