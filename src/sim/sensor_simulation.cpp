#include "omniloc/sim/sensor_simulation.hpp"

#include <algorithm>
#include <cmath>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/sim/random_streams.hpp"

namespace omniloc {

namespace {

/// The tracker's noise: per fix N(0, C) with std_m per axis and correlation rho between the
/// axes; with a correlation time, first-order Gauss-Markov from fix to fix (the same C).
struct TrackerNoise {
  double std_m;
  double rho;
  RandomStream stream;
  double carry = 0.0;  ///< exp(-period / correlation time); 0: white
  Eigen::Vector2d state = Eigen::Vector2d::Zero();
  bool started = false;

  TrackerNoise(const TrackerTruth& tracker, RandomStream random)
      : std_m(tracker.noise_std_m), rho(tracker.noise_correlation), stream(random) {
    if (tracker.noise_correlation_time_s > 0.0) {
      carry = std::exp(-1.0 / (tracker.rate_hz * tracker.noise_correlation_time_s));
    }
  }

  Eigen::Vector2d draw() {
    const double a = stream.normal(1.0);
    const double b = stream.normal(1.0);
    const Eigen::Vector2d fresh =
        std_m * Eigen::Vector2d(a, rho * a + std::sqrt(1.0 - rho * rho) * b);
    if (carry == 0.0) {
      return fresh;
    }
    state = started ? Eigen::Vector2d(carry * state + std::sqrt(1.0 - carry * carry) * fresh)
                    : fresh;  // stationary from the first fix
    started = true;
    return state;
  }
};

Eigen::Vector2d reading(const SimulatorConfig& config, const Eigen::Vector2d& p_true,
                        TrackerNoise& noise) {
  const Eigen::Vector2d seen =
      trackerDistorted(config) ? config.tracker.distortion.apply(p_true) : p_true;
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
  return systematicErrors(config.noise);
}

namespace {

/// The true gyro of a config: readings from true heading changes (3.15-3.16).
class GyroSensor {
 public:
  explicit GyroSensor(const SimulatorConfig& config)
      : g_(config.gyro),
        noisy_(config.noise != NoiseLevel::kNone),
        drift_(noisy_ ? g_.drift_radps : 0.0),
        asymmetry_(systematicErrors(config.noise) ? g_.scale_asymmetry : 0.0),
        stream_(config.seed, NoiseSource::kGyro),
        wander_stream_(config.seed, NoiseSource::kGyroDriftWander) {
    if (noisy_ && g_.drift_instability_radps > 0.0) {
      wander_ = wander_stream_.normal(g_.drift_instability_radps * g_.drift_instability_radps);
    }
  }

  /// The first reading closes an interval before the log: drift only.
  double firstRate() const { return drift_ + wander_; }

  /// The mean raw rate over an interval dt in which the heading changed by dpsi.
  double rate(double dpsi, double dt) {
    const double scale = g_.scale * (1.0 + (dpsi >= 0.0 ? asymmetry_ : -asymmetry_));
    const double variance =
        noisy_ ? g_.time_variance_rad2_per_s * dt + g_.rate_variance_rad2_per_rad * std::abs(dpsi)
               : 0.0;
    const double drift = drift_ + wanderOver(dt);
    return (scale * dpsi + drift * dt + stream_.normal(variance)) / dt;
  }

 private:
  /// The drift's wander, first-order Gauss-Markov: its mean over the next dt (the mean of the
  /// interval's ends; the process moves by about 1e-6 of its std in 8 ms).
  double wanderOver(double dt) {
    if (!noisy_ || g_.drift_instability_radps <= 0.0) {
      return 0.0;
    }
    const double a = std::exp(-dt / g_.drift_correlation_time_s);
    const double sigma = g_.drift_instability_radps;
    const double before = wander_;
    wander_ = a * wander_ + wander_stream_.normal(sigma * sigma * (1.0 - a * a));
    return 0.5 * (before + wander_);
  }

  const GyroTruth& g_;
  bool noisy_;
  double drift_;
  double asymmetry_;
  RandomStream stream_;
  RandomStream wander_stream_;
  double wander_ = 0.0;  ///< the drift's departure from drift_ now [rad/s]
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
  TrackerNoise noise(tr, RandomStream(config.seed, NoiseSource::kTrackerNoise));
  RandomStream jitter(config.seed, NoiseSource::kTrackerDelayJitter);
  const bool jittered = config.noise != NoiseLevel::kNone && tr.delay_jitter_std_s > 0.0;
  const double max_jitter = 0.45 / tr.rate_hz;  // fixes keep their order
  std::vector<TrackerSample> out;
  if (groundtruth.size() < 2) {
    return out;
  }
  const double t0 = groundtruth.front().t_s;
  const double t_end = groundtruth.back().t_s;
  for (int j = 0;; ++j) {
    const double t_measured = t0 + j / tr.rate_hz;
    const double late =
        jittered ? std::clamp(jitter.normal(tr.delay_jitter_std_s * tr.delay_jitter_std_s),
                              -max_jitter, max_jitter)
                 : 0.0;
    const double t_arrival = t_measured + tr.delay_s + late;
    if (t_measured + tr.delay_s - max_jitter > t_end) {
      break;
    }
    const Eigen::Vector2d z = reading(config, positionAt(groundtruth, t_measured), noise);
    if (t_arrival <= t_end) {
      out.push_back({t_arrival, z});
    }
  }
  return out;
}

TrackerSurvey simulateTrackerSurvey(const SimulatorConfig& config) {
  const TrackerTruth& tr = config.tracker;
  TrackerNoise noise(tr, RandomStream(config.seed, NoiseSource::kTrackerSurvey));
  TrackerSurvey survey;
  survey.xs = tr.grid_xs;
  survey.ys = tr.grid_ys;
  const int readings =
      std::max(1, static_cast<int>(std::lround(tr.survey_duration_s * tr.rate_hz)));
  // The probe stands near each nominal point, off by its own placement error; the survey
  // records the nominal point (what the surveyor meant), the readings are of where it stood.
  RandomStream placement(config.seed, NoiseSource::kSurveyPlacement);
  const double placement_variance = config.noise == NoiseLevel::kNone
                                        ? 0.0
                                        : tr.survey_placement_std_m * tr.survey_placement_std_m;
  auto stand = [&](const Eigen::Vector2d& p, bool check) {
    SurveyPoint point{p, {}, check};
    const double dx = placement.normal(placement_variance);  // x first: arguments are unordered
    const double dy = placement.normal(placement_variance);
    const Eigen::Vector2d probe = p + Eigen::Vector2d(dx, dy);
    point.readings.reserve(readings);
    for (int r = 0; r < readings; ++r) {
      point.readings.push_back(reading(config, probe, noise));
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
