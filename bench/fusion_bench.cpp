// The two-stage filter: ns per odometry+gyro sample, per tracker fix (on time and 180 ms late),
// and the whole 60 s workload (7,500 odometry, 7,500 gyro, 1,800 tracker events) beside a
// textbook fixed-size 3-state EKF doing the same number of predicts and updates. Late fixes reach
// the later steps through the cross-covariance (the default) or by replay
// (BM_FusionWorkload60sReplay); BM_FusionLateAgreement reports how far the two estimates differ.
// Run: build/release/bench/omniloc_bench --benchmark_filter=Fusion --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "fusion_workload.hpp"
#include "omniloc/estimator/estimator.hpp"
#include "omniloc/filters/small_ldlt.hpp"

namespace {

using namespace omniloc;
using namespace omniloc::bench;

void BM_FusionWorkload60s(benchmark::State& state) {
  const double delay = static_cast<double>(state.range(0)) / 1000.0;
  const Workload w(delay);
  const TrackerCalibration table(flatGrid(), 0.01);
  for (auto _ : state) {
    Estimator e(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}),
                settings(delay), table, Pose2(2.5, 0.75, 0.0));
    for (const Workload::Event& ev : w.events) {
      feed(e, w, ev);
    }
    benchmark::DoNotOptimize(e.pose());
  }
  state.counters["events"] = static_cast<double>(w.events.size());
}
BENCHMARK(BM_FusionWorkload60s)
    ->Arg(0)
    ->Arg(180)
    ->ArgNames({"delay_ms"})
    ->Unit(benchmark::kMicrosecond);

/// The same workload with late fixes replayed (LateUpdate::kReplay), the exact method.
void BM_FusionWorkload60sReplay(benchmark::State& state) {
  const double delay = static_cast<double>(state.range(0)) / 1000.0;
  const Workload w(delay);
  const TrackerCalibration table(flatGrid(), 0.01);
  for (auto _ : state) {
    Estimator e(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}),
                settings(delay, LateUpdate::kReplay), table, Pose2(2.5, 0.75, 0.0));
    for (const Workload::Event& ev : w.events) {
      feed(e, w, ev);
    }
    benchmark::DoNotOptimize(e.pose());
  }
  state.counters["events"] = static_cast<double>(w.events.size());
}
BENCHMARK(BM_FusionWorkload60sReplay)
    ->Arg(180)
    ->ArgNames({"delay_ms"})
    ->Unit(benchmark::kMicrosecond);

/// Not a timing: the workload with fixes 180 ms late through the cross-covariance and through
/// replay, side by side; counters give the largest difference of the newest estimate over the
/// run (position [m], heading [rad], covariance relative to its largest entry) and at the end.
/// noise_mm: white noise on the fixes (0: on the circle), so that the fixes move the estimate.
void BM_FusionLateAgreement(benchmark::State& state) {
  const double delay = 0.18;
  const Workload w(delay, static_cast<double>(state.range(0)) * 1e-3);
  const TrackerCalibration table(flatGrid(), 0.01);
  double position = 0.0;
  double heading = 0.0;
  double covariance = 0.0;
  double final_position = 0.0;
  for (auto _ : state) {
    const OdometryModel model(thesisPlatform(), KinematicsMethod::kLeastSquares, {});
    Estimator cross(model, settings(delay), table, Pose2(2.5, 0.75, 0.0));
    Estimator replay(model, settings(delay, LateUpdate::kReplay), table, Pose2(2.5, 0.75, 0.0));
    for (const Workload::Event& ev : w.events) {
      feed(cross, w, ev);
      feed(replay, w, ev);
      position =
          std::max(position, (cross.pose().translation() - replay.pose().translation()).norm());
      heading = std::max(heading, std::abs(cross.pose().heading() - replay.pose().heading()));
      covariance =
          std::max(covariance, (cross.covariance() - replay.covariance()).cwiseAbs().maxCoeff() /
                                   replay.covariance().cwiseAbs().maxCoeff());
    }
    final_position = (cross.pose().translation() - replay.pose().translation()).norm();
  }
  state.counters["max_dpos_m"] = position;
  state.counters["max_dpsi_rad"] = heading;
  state.counters["max_dcov_rel"] = covariance;
  state.counters["final_dpos_m"] = final_position;
}
BENCHMARK(BM_FusionLateAgreement)
    ->Arg(0)
    ->Arg(3)
    ->ArgNames({"noise_mm"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

/// Per event kind, with the latency distribution of each call (p50, p99) as counters.
void BM_FusionPerEvent(benchmark::State& state) {
  const double delay = static_cast<double>(state.range(0)) / 1000.0;
  const Workload w(delay);
  const TrackerCalibration table(flatGrid(), 0.01);
  std::vector<double> odometry_ns;
  std::vector<double> fix_ns;
  odometry_ns.reserve(kOdometrySamples);
  fix_ns.reserve(kOdometrySamples);
  for (auto _ : state) {
    Estimator e(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}),
                settings(delay), table, Pose2(2.5, 0.75, 0.0));
    for (const Workload::Event& ev : w.events) {
      const auto start = std::chrono::steady_clock::now();
      feed(e, w, ev);
      const double ns =
          std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start)
              .count();
      if (ev.kind == Workload::Event::kTracker) {
        fix_ns.push_back(ns);
      } else if (ev.kind == Workload::Event::kOdometry) {
        odometry_ns.push_back(ns);
      }
    }
  }
  auto quantile = [](std::vector<double>& v, double q) {
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
  };
  state.counters["odo_gyro_p50_ns"] = quantile(odometry_ns, 0.5);
  state.counters["odo_gyro_p99_ns"] = quantile(odometry_ns, 0.99);
  state.counters["fix_p50_ns"] = quantile(fix_ns, 0.5);
  state.counters["fix_p99_ns"] = quantile(fix_ns, 0.99);
}
BENCHMARK(BM_FusionPerEvent)
    ->Arg(0)
    ->Arg(180)
    ->ArgNames({"delay_ms"})
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(20);

/// The 2 x 3 gain K^T = S^-1 (H P) of the yardstick's position update: Eigen's pivoted LDLT as a
/// textbook would write it, or the SmallLdlt the estimator uses.
Eigen::Matrix<double, 2, 3> yardstickGainTransposed(const Eigen::Matrix2d& S,
                                                    const Eigen::Matrix<double, 2, 3>& HP,
                                                    bool small_ldlt) {
  if (small_ldlt) {
    return SmallLdlt<2>(S).solve(HP);
  }
  return Eigen::LDLT<Eigen::Matrix2d>(S).solve(HP);
}

/// Yardstick: a textbook 3-state EKF doing 7,500 predicts, 7,500 scalar (gyro) updates and
/// 1,800 position updates, fixed-size Eigen, gain by LDLT solve, Joseph form. Arg 1 solves for
/// the gain as the estimator does (SmallLdlt), so the comparison does not credit the estimator
/// with the solver alone.
void BM_FusionYardstick60s(benchmark::State& state) {
  const bool small_ldlt = state.range(0) != 0;
  for (auto _ : state) {
    Eigen::Vector3d x(2.5, 0.75, 0.0);
    Eigen::Matrix3d P = Eigen::Matrix3d::Identity() * 1e-4;
    for (int k = 0; k < kOdometrySamples; ++k) {
      const double ds = 0.0024;
      const double dth = 0.0014;
      const double a = x(2) + 0.5 * dth;
      const double c = std::cos(a);
      const double s = std::sin(a);
      x += Eigen::Vector3d(ds * c, ds * s, dth);
      Eigen::Matrix3d F;
      F << 1, 0, -ds * s, 0, 1, ds * c, 0, 0, 1;
      const Eigen::Matrix3d Q = Eigen::Vector3d(3e-7, 1e-7, 6e-7).asDiagonal();
      P = F * P * F.transpose() + Q;
      {  // heading update (gyro)
        const Eigen::Matrix<double, 1, 3> H(0, 0, 1);
        const double S = P(2, 2) + 7e-7;
        const Eigen::Vector3d K = P.col(2) / S;
        x += K * (dth - dth);
        const Eigen::Matrix3d IKH = Eigen::Matrix3d::Identity() - K * H;
        P = IKH * P * IKH.transpose() + K * 7e-7 * K.transpose();
      }
      if (k % kFixEvery == 0) {
        Eigen::Matrix<double, 2, 3> H;
        H << 1, 0, 0, 0, 1, 0;
        const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 1e-4;
        const Eigen::Matrix2d S = H * P * H.transpose() + R;
        const Eigen::Matrix<double, 3, 2> K =
            yardstickGainTransposed(S, H * P, small_ldlt).transpose();
        x += K * (Eigen::Vector2d(x(0), x(1)) + Eigen::Vector2d(1e-3, 0) - H * x);
        const Eigen::Matrix3d IKH = Eigen::Matrix3d::Identity() - K * H;
        P = IKH * P * IKH.transpose() + K * R * K.transpose();
      }
    }
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(P);
  }
}
BENCHMARK(BM_FusionYardstick60s)
    ->Arg(0)
    ->Arg(1)
    ->ArgNames({"small_ldlt"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
