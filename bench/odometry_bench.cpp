// ns per odometry sample (kinematics + increment covariance + pose and covariance propagation),
// beside a plain textbook fixed-size 3-state EKF predict as the yardstick.
// Run: build/release/bench/omniloc_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <array>
#include <cmath>

#include "omniloc/odometry/dead_reckoning.hpp"
#include "omniloc/odometry/pose_propagation.hpp"

namespace {

using namespace omniloc;

constexpr int kTable = 1024;

/// Readings of a platform on a gently curving path. Worst case: every module's steering moves
/// in every sample. Steady: steering held (straights, AWC circles), drive only.
struct SampleSource {
  std::array<std::array<double, 4>, kTable> steer{};
  OdometrySample sample;
  int k = 0;

  explicit SampleSource(bool steering_moves = true) {
    for (int j = 0; j < kTable; ++j) {
      for (int i = 0; i < 4; ++i) {
        steer[j][i] = steering_moves ? 0.2 * std::sin(0.01 * j + i) : 0.2 * std::sin(i);
      }
    }
    sample.module_count = 4;
  }
  const OdometrySample& next() {
    ++k;
    sample.t_s = k * 0.008;
    const auto& s = steer[k % kTable];
    for (int i = 0; i < 4; ++i) {
      sample.drive_rad[i] += 0.048 + 0.0005 * i;
      sample.steer_rad[i] = s[i];
    }
    return sample;
  }
};

void BM_OdometrySample(benchmark::State& state, KinematicsMethod method, bool steering_moves) {
  DeadReckoning dr(OdometryModel(thesisPlatform(), method, {}), Pose2());
  SampleSource source(steering_moves);
  dr.addOdometry(source.next());
  for (auto _ : state) {
    benchmark::DoNotOptimize(dr.addOdometry(source.next()));
  }
  benchmark::DoNotOptimize(dr.covariance());
}
BENCHMARK_CAPTURE(BM_OdometrySample, lsq, KinematicsMethod::kLeastSquares, true);
BENCHMARK_CAPTURE(BM_OdometrySample, averaging, KinematicsMethod::kAveraging, true);
BENCHMARK_CAPTURE(BM_OdometrySample, lsq_steady, KinematicsMethod::kLeastSquares, false);
BENCHMARK_CAPTURE(BM_OdometrySample, averaging_steady, KinematicsMethod::kAveraging, false);

void BM_OdometryIncrement(benchmark::State& state) {
  const OdometryModel model(thesisPlatform(), KinematicsMethod::kLeastSquares, {});
  SampleSource source;
  SteeringDirectionCache directions;
  OdometrySample previous = source.next();
  for (auto _ : state) {
    const OdometrySample& current = source.next();
    benchmark::DoNotOptimize(model.increment(previous, current, directions));
    previous = current;
  }
}
BENCHMARK(BM_OdometryIncrement);

void BM_PropagatePose(benchmark::State& state) {
  Pose2 pose;
  const Increment2 inc{0.002, 0.0001, 0.001};
  const bool jacobians = state.range(0) != 0;
  Eigen::Matrix3d J_pose;
  Eigen::Matrix3d J_inc;
  for (auto _ : state) {
    pose = jacobians ? propagatePose(pose, inc, &J_pose, &J_inc) : propagatePose(pose, inc);
    benchmark::DoNotOptimize(pose);
    benchmark::DoNotOptimize(J_inc);
  }
}
BENCHMARK(BM_PropagatePose)->Arg(0)->Arg(1)->ArgNames({"jacobians"});

/// The yardstick: a textbook unicycle EKF predict, x = f(x, u), P = F P F^T + G Q G^T, with
/// u = (distance, heading change) from two wheel encoders, fixed-size Eigen throughout.
void BM_TextbookEkfPredict(benchmark::State& state) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  const double half_track = 0.2;
  const double k = 1.4e-4;
  double right = 0.0;
  double left = 0.0;
  int n = 0;
  for (auto _ : state) {
    ++n;
    const double d_right = 0.0024 + 1e-6 * (n % 7);
    const double d_left = 0.0023 + 1e-6 * (n % 5);
    right += d_right;
    left += d_left;
    const double ds = 0.5 * (d_right + d_left);
    const double dtheta = (d_right - d_left) / (2.0 * half_track);
    const double a = x(2) + 0.5 * dtheta;
    const double c = std::cos(a);
    const double s = std::sin(a);
    x += Eigen::Vector3d(ds * c, ds * s, dtheta);
    Eigen::Matrix3d F;
    F << 1, 0, -ds * s, 0, 1, ds * c, 0, 0, 1;
    Eigen::Matrix<double, 3, 2> G;
    G << 0.5 * c - ds * s / (4 * half_track), 0.5 * c + ds * s / (4 * half_track),
        0.5 * s + ds * c / (4 * half_track), 0.5 * s - ds * c / (4 * half_track),
        1.0 / (2 * half_track), -1.0 / (2 * half_track);
    const Eigen::Matrix2d Q = Eigen::Vector2d(k * std::abs(d_right), k * std::abs(d_left)).asDiagonal();
    P = F * P * F.transpose() + G * Q * G.transpose();
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(P);
  }
  benchmark::DoNotOptimize(right + left);
}
BENCHMARK(BM_TextbookEkfPredict);

}  // namespace

BENCHMARK_MAIN();
