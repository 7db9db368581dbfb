#include "omniloc/sim/sensor_simulation.hpp"

#include <cmath>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/sim/random_streams.hpp"

namespace omniloc {

namespace {

struct TrackerNoise {
  double std_m;
  double rho;
  RandomStream stream;

  Eigen::Vector2d draw() {
    const double a = stream.normal(1.0);
    const double b = stream.normal(1.0);
    return std_m * Eigen::Vector2d(a, rho * a + std::sqrt(1.0 - rho * rho) * b);
  }
};

Eigen::Vector2d reading(const SimulatorConfig& config, const Eigen::Vector2d& p_true,
                        TrackerNoise& noise) {
  const Eigen::Vector2d seen = trackerDistorted(config) ? config.tracker.distortion.apply(p_true)
                                                        : p_true;
  return config.noise == NoiseLevel::kNone ? seen : Eigen::Vector2d(seen + noise.draw());
}

Eigen::Vector2d positionAt(const std::vector<TimedPose>& truth, double t_s) {
  // Ground truth is evenly spaced from t = truth[0].t_s.
  const double dt = truth[1].t_s - truth[0].t_s;
  const double k = (t_s - truth[0].t_s) / dt;
  const std::size_t i = std::min(truth.size() - 2, static_cast<std::size_t>(std::max(0.0, k)));
  const double w = std::clamp(k - static_cast<double>(i), 0.0, 1.0);
  return (1.0 - w) * truth[i].T_world_platform.translation() +
         w * truth[i + 1].T_world_platform.translation();
}

}  // namespace

bool trackerDistorted(const SimulatorConfig& config) {
  return config.noise == NoiseLevel::kDefault;
}

namespace {

/// The true gyro of a config: readings from true heading changes (3.15-3.16).
class GyroSensor {
 public:
  explicit GyroSensor(const SimulatorConfig& config)
      : g_(config.gyro),
        noisy_(config.noise != NoiseLevel::kNone),
        drift_(noisy_ ? g_.drift_radps : 0.0),
        asymmetry_(config.noise == NoiseLevel::kDefault ? g_.scale_asymmetry : 0.0),
        stream_(config.seed, NoiseSource::kGyro) {}

  /// The first reading closes an interval before the log: drift only.
  double firstRate() const { return drift_; }

  /// The mean raw rate over an interval dt in which the heading changed by dpsi.
  double rate(double dpsi, double dt) {
    const double scale = g_.scale * (1.0 + (dpsi >= 0.0 ? asymmetry_ : -asymmetry_));
    const double variance =
        noisy_ ? g_.time_variance_rad2_per_s * dt + g_.rate_variance_rad2_per_rad * std::abs(dpsi)
               : 0.0;
    return (scale * dpsi + drift_ * dt + stream_.normal(variance)) / dt;
  }

 private:
  const GyroTruth& g_;
  bool noisy_;
  double drift_;
  double asymmetry_;
  RandomStream stream_;
};

}  // namespace

std::vector<GyroSample> simulateGyro(const SimulatorConfig& config,
                                     const std::vector<TimedPose>& groundtruth) {
  GyroSensor gyro(config);
  std::vector<GyroSample> out;
  out.reserve(groundtruth.size());
  for (std::size_t k = 0; k < groundtruth.size(); ++k) {
    if (k == 0) {
      out.push_back({groundtruth[0].t_s, gyro.firstRate()});
      continue;
    }
    const double dt = groundtruth[k].t_s - groundtruth[k - 1].t_s;
    const double dpsi = angleDifference(groundtruth[k].T_world_platform.heading(),
                                        groundtruth[k - 1].T_world_platform.heading());
    out.push_back({groundtruth[k].t_s, gyro.rate(dpsi, dt)});
  }
  return out;
}

std::vector<GyroSample> simulateStandstillGyro(const SimulatorConfig& config, double duration_s) {
  GyroSensor gyro(config);
  const double dt = 1.0 / config.odometry_rate_hz;
  const auto n = static_cast<std::size_t>(std::floor(duration_s * config.odometry_rate_hz)) + 1;
  std::vector<GyroSample> out;
  out.reserve(n);
  out.push_back({0.0, gyro.firstRate()});
  for (std::size_t k = 1; k < n; ++k) {
    out.push_back({static_cast<double>(k) * dt, gyro.rate(0.0, dt)});
  }
  return out;
}

std::vector<TrackerSample> simulateTracker(const SimulatorConfig& config,
                                           const std::vector<TimedPose>& groundtruth) {
  const TrackerTruth& tr = config.tracker;
  TrackerNoise noise{tr.noise_std_m, tr.noise_correlation,
                     RandomStream(config.seed, NoiseSource::kTrackerNoise)};
  std::vector<TrackerSample> out;
  if (groundtruth.size() < 2) {
    return out;
  }
  const double t0 = groundtruth.front().t_s;
  const double t_end = groundtruth.back().t_s;
  for (int j = 0;; ++j) {
    const double t_measured = t0 + j / tr.rate_hz;
    const double t_arrival = t_measured + tr.delay_s;
    if (t_arrival > t_end) {
      break;
    }
    out.push_back({t_arrival, reading(config, positionAt(groundtruth, t_measured), noise)});
  }
  return out;
}

TrackerSurvey simulateTrackerSurvey(const SimulatorConfig& config) {
  const TrackerTruth& tr = config.tracker;
  TrackerNoise noise{tr.noise_std_m, tr.noise_correlation,
                     RandomStream(config.seed, NoiseSource::kTrackerSurvey)};
  TrackerSurvey survey;
  survey.xs = tr.grid_xs;
  survey.ys = tr.grid_ys;
  const int readings = std::max(1, static_cast<int>(std::lround(tr.survey_duration_s * tr.rate_hz)));
  auto stand = [&](const Eigen::Vector2d& p, bool check) {
    SurveyPoint point{p, {}, check};
    point.readings.reserve(readings);
    for (int r = 0; r < readings; ++r) {
      point.readings.push_back(reading(config, p, noise));
    }
    survey.points.push_back(std::move(point));
  };
  for (double y : tr.grid_ys) {
    for (double x : tr.grid_xs) {
      stand({x, y}, false);
    }
  }
  for (std::size_t j = 0; j + 1 < tr.grid_ys.size(); ++j) {
    for (std::size_t i = 0; i + 1 < tr.grid_xs.size(); ++i) {
      stand({0.5 * (tr.grid_xs[i] + tr.grid_xs[i + 1]), 0.5 * (tr.grid_ys[j] + tr.grid_ys[j + 1])},
            true);
    }
  }
  return survey;
}

}  // namespace omniloc
