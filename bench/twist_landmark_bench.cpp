// A robot that logs its twist and sees mapped landmarks: the whole 900 s MRCLAM-shaped run
// (60,000 twist samples at about 67 Hz, 4,000 range-bearing sightings, the log 0.22 s ahead of
// the motion so every sighting is applied about 15 steps late and re-propagated).
// Run: build/release/bench/omniloc_bench --benchmark_filter=TwistLandmark

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "omniloc/estimator/estimator.hpp"
#include "omniloc/geometry/increment2.hpp"

namespace {

using namespace omniloc;

struct TwistLandmarkWorkload {
  std::vector<TwistSample> twist;
  std::vector<LandmarkObservation> sightings;  ///< merged into the twist stream by time
  FusionSettings settings;
  TwistParameters parameters;

  TwistLandmarkWorkload() {
    std::vector<Landmark> landmarks;
    for (int i = 0; i < 15; ++i) {
      landmarks.push_back({6 + i, Eigen::Vector2d(-7.0 + i, i % 2 == 0 ? -4.0 : 4.0)});
    }
    settings.use_gyro = false;
    settings.use_tracker = false;
    settings.landmarks.use = true;
    settings.landmarks.map = LandmarkMap(landmarks);
    parameters.latency_s = 0.22;
    Pose2 pose(0.0, 0.0, 0.0);
    const double dt = 0.015;
    for (int k = 0; k < 60000; ++k) {
      const double t = k * dt;
      const double v = 0.07;
      const double omega = 0.3 * std::sin(0.05 * t);
      twist.push_back({t, v, 0.0, omega});
      if (k % 13 == 0) {  // 4,600 sightings
        const Landmark& l = landmarks[static_cast<std::size_t>(k / 13) % landmarks.size()];
        const Eigen::Vector2d d = pose.rotation().inverse() * (l.p_world - pose.translation());
        sightings.push_back({t, l.id, d.norm(), std::atan2(d.y(), d.x())});
      }
      pose = pose * exp(Increment2{v * dt, 0.0, omega * dt});
    }
  }
};

void BM_TwistLandmarkRun900s(benchmark::State& state) {
  const TwistLandmarkWorkload w;
  std::uint64_t applied = 0;
  for (auto _ : state) {
    Estimator estimator(IncrementSource(w.parameters), w.settings, std::nullopt,
                        PoseEstimate{0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-4});
    std::size_t s = 0;
    for (const TwistSample& sample : w.twist) {
      estimator.addTwist(sample);
      while (s < w.sightings.size() && w.sightings[s].t_s <= sample.t_s) {
        estimator.addLandmark(w.sightings[s++]);
      }
    }
    applied = estimator.counters().of(AbsoluteSensor::kLandmarks).applied;
    benchmark::DoNotOptimize(estimator.pose());
  }
  state.counters["sightings_applied"] = static_cast<double>(applied);
  state.counters["twist_samples"] = static_cast<double>(w.twist.size());
}
BENCHMARK(BM_TwistLandmarkRun900s)->Unit(benchmark::kMillisecond);

}  // namespace
