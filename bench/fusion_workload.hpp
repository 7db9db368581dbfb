#pragma once
// The fused estimator's 60 s workload (bench/fusion_bench.cpp), shared with the stereo
// workload's yardstick (bench/stereo_workload_bench.cpp): a circle of R = 1.75 m at 0.3 m/s as
// 7,500 odometry, 7,500 gyro and about 1,800 tracker events in arrival order.

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "omniloc/estimator/estimator.hpp"

namespace omniloc::bench {

inline constexpr int kOdometrySamples = 7500;  // 60 s at 125 Hz
inline constexpr int kFixEvery = 4;            // 1,800 fixes in 60 s (30 Hz)

inline TrackerGrid flatGrid() {
  TrackerGrid grid;
  grid.xs = thesisGridAxis();
  grid.ys = thesisGridAxis();
  for (double y : grid.ys) {
    for (double x : grid.xs) {
      grid.measured.emplace_back(x + 0.01 * std::sin(y), y + 0.01 * std::cos(x));
      grid.covariance.push_back(Eigen::Matrix2d::Identity() * 1e-5);
    }
  }
  return grid;
}

/// A 60 s circle of R = 1.75 m at 0.3 m/s: odometry, gyro and tracker events in arrival order.
/// Each kind's samples are kept in their own vector and an event names one of them, so the
/// benchmark streams about 1.2 MB per pass (mostly the odometry, 144 bytes a sample) rather than
/// 3.2 MB of mostly empty fat events: a driver hands each sample over once, fresh in cache.
struct Workload {
  struct Event {
    enum Kind : std::uint32_t { kOdometry, kGyro, kTracker } kind;
    std::uint32_t index;  ///< into the kind's vector
  };
  std::vector<Event> events;
  std::vector<OdometrySample> odometry;
  std::vector<GyroSample> gyro;
  std::vector<TrackerSample> fixes;

  /// fix_noise_m: white noise on each fix (0: the fixes lie on the circle).
  explicit Workload(double delay_s, double fix_noise_m = 0.0) {
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, fix_noise_m > 0.0 ? fix_noise_m : 1.0);
    const Platform platform = thesisPlatform();
    const double v = 0.3;
    const double omega = v / 1.75;
    OdometrySample s;
    s.module_count = 4;
    for (int k = 0; k < kOdometrySamples; ++k) {
      const double t = 0.008 * k;
      s.t_s = t;
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector2d p = platform.modules[i].p_contact_in_platform;
        const Eigen::Vector2d wheel(v - omega * p.y(), omega * p.x());
        s.steer_rad[i] = std::atan2(wheel.y(), wheel.x()) + 0.002 * std::sin(3.0 * t + i);
        s.drive_rad[i] = wheel.norm() * t / platform.modules[i].wheel_radius_m;
      }
      add(Event::kGyro, gyro, GyroSample{t, 0.9835 * omega});
      add(Event::kOdometry, odometry, s);
      if (k % kFixEvery == 0 && t >= delay_s) {
        const double a = omega * (t - delay_s);
        Eigen::Vector2d p(2.5 + 1.75 * std::sin(a), 0.75 + 1.75 * (1.0 - std::cos(a)));
        if (fix_noise_m > 0.0) {
          p += Eigen::Vector2d(noise(rng), noise(rng));
        }
        add(Event::kTracker, fixes, TrackerSample{t, p});
      }
    }
  }

 private:
  template <typename Sample>
  void add(Event::Kind kind, std::vector<Sample>& samples, const Sample& sample) {
    events.push_back({kind, static_cast<std::uint32_t>(samples.size())});
    samples.push_back(sample);
  }
};

inline FusionSettings settings(double delay_s,
                               LateUpdate late_update = LateUpdate::kCrossCovariance) {
  FusionSettings f;
  f.tracker_delay_s = delay_s;
  f.drift_from_standstill = false;
  f.absolute.late_update = late_update;
  return f;
}

inline void feed(Estimator& e, const Workload& w, const Workload::Event& ev) {
  switch (ev.kind) {
    case Workload::Event::kOdometry:
      e.addOdometry(w.odometry[ev.index]);
      break;
    case Workload::Event::kGyro:
      e.addGyro(w.gyro[ev.index]);
      break;
    case Workload::Event::kTracker:
      e.addTracker(w.fixes[ev.index]);
      break;
  }
}

/// The estimator of BM_FusionWorkload60s (LSQ, calibrated fixes, starting on the circle).
inline Estimator fusionEstimator(double delay_s, const TrackerCalibration& table,
                                 LateUpdate late_update = LateUpdate::kCrossCovariance) {
  return Estimator(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}),
                   settings(delay_s, late_update), table, Pose2(2.5, 0.75, 0.0));
}

}  // namespace omniloc::bench
