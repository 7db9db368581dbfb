// The augmented EKF: ns per predict at n landmarks (deferred: constant in n), per image
// interval (62 predicts and a flushTo), per predict + flush + landmark update at n, the 60 s
// camera workload (7,500 predicts, 120 images of 5 landmarks), and the yardstick: one 2-D
// landmark update of a fixed-size 13-state EKF (pose + 5 landmarks,
// Eigen::Matrix<double, 13, 13>, the project's ekfUpdate).
// Run: build/release/bench/omniloc_bench --benchmark_filter='Augmented|Ekf13'

#include <benchmark/benchmark.h>

#include <cmath>

#include "ekf13_yardstick.hpp"
#include "omniloc/filters/augmented_filter.hpp"
#include "omniloc/filters/ekf_update.hpp"

namespace {

using namespace omniloc;

constexpr double kDt = 0.008;
const Eigen::Matrix2d kR = Eigen::Matrix2d::Identity() * 1e-4;
const Eigen::Matrix3d kQ = Eigen::Matrix3d::Identity() * 1e-8;

Increment2 incrementAt(int k) {
  return {0.0024, 0.0001, 0.002 * std::sin(0.01 * k)};
}

/// A filter with n landmarks whose covariance is dense (entered, moved, updated).
AugmentedFilter filterWith(int n) {
  AugmentedFilterConfig config;
  config.max_landmarks = 20;
  AugmentedFilter f(config);
  f.initialise(0.0, Pose2(1.0, 1.0, 0.3), Eigen::Matrix3d::Identity() * 1e-4);
  for (int i = 0; i < n; ++i) {
    f.addLandmark(i, {2.0 + 0.1 * i, -1.0 + 0.1 * i}, kR);
  }
  for (int k = 1; k <= 50; ++k) {
    f.predict(k * kDt, incrementAt(k), kQ);
  }
  f.flush();
  for (int i = 0; i < n; ++i) {
    f.updateLandmark(static_cast<std::size_t>(i),
                     f.landmark(static_cast<std::size_t>(i)).p_platform, kR);
  }
  return f;
}

void BM_AugmentedPredict(benchmark::State& state) {
  AugmentedFilter f = filterWith(static_cast<int>(state.range(0)));
  int k = 51;
  for (auto _ : state) {
    f.predict(k * kDt, incrementAt(k), kQ);
    ++k;
    benchmark::DoNotOptimize(f.pendingCount());
  }
  // Includes the forced flush of the full ring every 448 predicts (the capacity 512 less the
  // eighth kept), O(n^2) / 448 per predict.
  state.counters["forced_flushes"] = static_cast<double>(f.counters().forced_flushes);
}
BENCHMARK(BM_AugmentedPredict)->Arg(0)->Arg(5)->Arg(10)->Arg(20);

void BM_AugmentedImageInterval(benchmark::State& state) {
  // One image interval without its updates: 62 predicts (0.5 s) and the image's flushTo, which
  // applies 53 and keeps 9 pending (re-compounded). The flush alone is this less 62 predicts
  // (BM_AugmentedPredict): timing it apart would need PauseTiming, which costs more than it.
  AugmentedFilter f = filterWith(static_cast<int>(state.range(0)));
  int k = 51;
  for (auto _ : state) {
    for (int i = 0; i < 62; ++i, ++k) {
      f.predict(k * kDt, incrementAt(k), kQ);
    }
    benchmark::DoNotOptimize(f.flushTo((k - 10) * kDt));
  }
}
BENCHMARK(BM_AugmentedImageInterval)->Arg(0)->Arg(5)->Arg(10)->Arg(20);

void BM_AugmentedLandmarkUpdate(benchmark::State& state) {
  // A predict, the flush it needs and one landmark update, at n landmarks.
  const int n = static_cast<int>(state.range(0));
  AugmentedFilter f = filterWith(n);
  int k = 51;
  std::size_t slot = 0;
  for (auto _ : state) {
    f.predict(k * kDt, incrementAt(k), kQ);
    ++k;
    f.flush();
    const Eigen::Vector2d z = f.landmark(slot).p_platform + Eigen::Vector2d(0.001, -0.001);
    benchmark::DoNotOptimize(f.updateLandmark(slot, z, kR));
    slot = (slot + 1) % static_cast<std::size_t>(n);
  }
}
BENCHMARK(BM_AugmentedLandmarkUpdate)->Arg(1)->Arg(5)->Arg(10)->Arg(20);

void BM_AugmentedWorkload60s(benchmark::State& state) {
  // 7,500 predicts (125 Hz) and 120 images (2 Hz) of 5 landmarks: flushTo the exposure 9 steps
  // back, then 5 landmark updates.
  for (auto _ : state) {
    state.PauseTiming();
    AugmentedFilter f = filterWith(5);
    state.ResumeTiming();
    int frames = 0;
    for (int k = 51; k < 51 + 7500; ++k) {
      f.predict(k * kDt, incrementAt(k), kQ);
      if ((k - 51) % 62 == 61 && frames < 120) {
        ++frames;
        f.flushTo((k - 9) * kDt);
        for (std::size_t i = 0; i < 5; ++i) {
          const Eigen::Vector2d z = f.landmark(i).p_platform + Eigen::Vector2d(0.001, -0.001);
          benchmark::DoNotOptimize(f.updateLandmark(i, z, kR));
        }
      }
    }
    benchmark::DoNotOptimize(f.pose());
  }
}
BENCHMARK(BM_AugmentedWorkload60s)->Unit(benchmark::kMicrosecond);

void BM_FixedSizeEkf13LandmarkUpdate(benchmark::State& state) {
  // The yardstick: pose + 5 landmarks in a fixed 13 x 13 covariance, one 2-D landmark update
  // (selection H) by the project's fixed-size ekfUpdate (LDL^T gain, Joseph form).
  bench::FixedSizeEkf13 ekf(bench::FixedSizeEkf13::denseCovariance());
  for (auto _ : state) {
    ekf.landmarkUpdate();
    benchmark::DoNotOptimize(ekf.state());
  }
}
BENCHMARK(BM_FixedSizeEkf13LandmarkUpdate);

}  // namespace
