#include "omniloc/sim/simulator_config.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniloc/sim/random_streams.hpp"

namespace omniloc {

namespace {

void requirePositive(double value, const char* field) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("simulator: ") + field + " must be positive");
  }
}

void requirePerModule(const std::vector<double>& values, int modules, const char* field) {
  if (!values.empty() && static_cast<int>(values.size()) != modules) {
    throw std::invalid_argument(std::string("simulator: ") + field + " has " +
                                std::to_string(values.size()) + " entries for " +
                                std::to_string(modules) + " wheel modules");
  }
  for (double v : values) {
    if (!std::isfinite(v)) {
      throw std::invalid_argument(std::string("simulator: ") + field + " must be finite");
    }
  }
}

void requireNonNegative(double value, const char* name) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    throw std::invalid_argument(std::string("simulator: ") + name + " must be finite and >= 0");
  }
}

}  // namespace

void SimulatorConfig::validate() const {
  platform.validate();
  requirePositive(odometry_rate_hz, "odometry rate");
  if (substeps < 1 || substeps > 1000) {
    throw std::invalid_argument("simulator: substeps must be within 1..1000");
  }
  requirePositive(steering.bandwidth_radps, "steering.bandwidth");
  requirePositive(steering.max_rate_radps, "steering.max_rate");
  if (!(steering.deadband_rad >= 0.0)) {
    throw std::invalid_argument("simulator: steering.deadband must be >= 0");
  }
  requirePositive(floor.longitudinal_stiffness, "floor.longitudinal_stiffness");
  requirePositive(floor.lateral_stiffness, "floor.lateral_stiffness");
  if (!(odometry.variance_basis_m2_per_m >= 0.0) ||
      !std::isfinite(odometry.variance_basis_m2_per_m)) {
    throw std::invalid_argument("simulator: odometry.variance_basis must be >= 0");
  }
  requirePerModule(odometry.radius_error, platform.moduleCount(), "odometry.radius_error");
  requirePerModule(odometry.steering_offset_error_rad, platform.moduleCount(),
                   "odometry.steering_offset_error");
  const double rho_min = -1.0 / std::max(1, platform.moduleCount() - 1);
  if (!(odometry.slip_correlation >= rho_min && odometry.slip_correlation <= 1.0)) {
    throw std::invalid_argument("simulator: odometry.slip_correlation must be within [" +
                                std::to_string(rho_min) + ", 1]");
  }
  requireNonNegative(odometry.radius_error_std, "odometry.radius_error_std");
  requireNonNegative(odometry.steering_offset_std_rad, "odometry.steering_offset_std");
  if (!(odometry.slip_outlier_probability >= 0.0 && odometry.slip_outlier_probability < 1.0)) {
    throw std::invalid_argument("simulator: odometry.slip_outlier_probability must be in [0, 1)");
  }
  requirePositive(odometry.slip_outlier_scale, "odometry.slip_outlier_scale");
  requirePositive(gyro.scale, "gyro.scale");
  if (!std::isfinite(gyro.drift_radps)) {
    throw std::invalid_argument("simulator: gyro.drift must be finite");
  }
  requireNonNegative(gyro.time_variance_rad2_per_s, "gyro.time_variance");
  requireNonNegative(gyro.rate_variance_rad2_per_rad, "gyro.rate_variance");
  requireNonNegative(gyro.scale_asymmetry, "gyro.scale_asymmetry");
  requireNonNegative(gyro.drift_instability_radps, "gyro.drift_instability");
  requirePositive(gyro.drift_correlation_time_s, "gyro.drift_correlation_time");
  requirePositive(tracker.rate_hz, "tracker.rate");
  requireNonNegative(tracker.delay_s, "tracker.delay");
  requireNonNegative(tracker.noise_std_m, "tracker.noise_std");
  if (!(std::abs(tracker.noise_correlation) < 1.0)) {
    throw std::invalid_argument("simulator: tracker.noise_correlation must be in (-1, 1)");
  }
  requirePositive(tracker.survey_duration_s, "tracker.survey_duration");
  requireNonNegative(tracker.survey_placement_std_m, "tracker.survey_placement_std");
  requireNonNegative(tracker.noise_correlation_time_s, "tracker.noise_correlation_time");
  requireNonNegative(tracker.delay_jitter_std_s, "tracker.delay_jitter");
}

SimulatorConfig realisticTruth(SimulatorConfig config) {
  config.noise = NoiseLevel::kRealistic;
  // Sizes and where they come from: docs/simulator.md, "A truth the filter does not share".
  config.gyro.drift_instability_radps = 100.0 * M_PI / 180.0 / 3600.0;
  config.gyro.drift_correlation_time_s = 3600.0;
  config.odometry.slip_correlation = -0.25;
  config.odometry.slip_outlier_probability = 0.02;
  config.odometry.slip_outlier_scale = 5.0;
  config.odometry.radius_error_std = 0.001;
  config.odometry.steering_offset_std_rad = 0.002;
  config.tracker.delay_s += 0.005;
  config.tracker.delay_jitter_std_s = 0.002;
  config.tracker.noise_correlation_time_s = 0.1;
  config.tracker.survey_placement_std_m = 0.03;
  return config;
}

bool systematicErrors(NoiseLevel level) {
  return level == NoiseLevel::kDefault || level == NoiseLevel::kRealistic;
}

DistortionSources defaultDistortionSources() {
  DistortionSources sources;
  sources[0] = {{5.6, 0.4}, {-0.05, 0.03}, 1.5};
  sources[1] = {{-0.6, 4.2}, {0.04, 0.045}, 1.8};
  sources[2] = {{2.2, 5.7}, {0.01, -0.05}, 1.4};
  return sources;
}

DistortionSources randomDistortionSources(std::uint64_t seed) {
  RandomStream stream(seed, NoiseSource::kTrackerField);
  constexpr double kSide_m = 5.0;  // the surveyed area is [0, 5] x [0, 5]
  DistortionSources sources;
  for (DistortionSource& source : sources) {
    const int wall = std::min(3, static_cast<int>(stream.uniform(0.0, 4.0)));
    const double along = stream.uniform(0.0, kSide_m);
    const double out = stream.uniform(0.4, 0.8);
    const double positions[4][2] = {
        {along, -out}, {kSide_m + out, along}, {along, kSide_m + out}, {-out, along}};
    source.centre_m = {positions[wall][0], positions[wall][1]};
    const double magnitude = stream.uniform(0.04, 0.065);
    const double direction = stream.uniform(-M_PI, M_PI);
    source.amplitude_m = magnitude * Eigen::Vector2d(std::cos(direction), std::sin(direction));
    source.width_m = stream.uniform(1.3, 1.9);
  }
  return sources;
}

Eigen::Vector2d TrackerDistortion::apply(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d r = p - centre_m;
  Eigen::Vector2d d = scale_error * r + rotation_rad * Eigen::Vector2d(-r.y(), r.x());
  for (const DistortionSource& source : sources) {
    const double w2 = source.width_m * source.width_m;
    d += source_scale * source.amplitude_m *
         std::exp(-0.5 * (p - source.centre_m).squaredNorm() / w2);
  }
  return p + d;
}

std::string toString(WheelMode mode) {
  return mode == WheelMode::kAdmissible ? "awc" : "iwc";
}

std::string toString(NoiseLevel level) {
  switch (level) {
    case NoiseLevel::kNone:
      return "none";
    case NoiseLevel::kRandom:
      return "random";
    case NoiseLevel::kRealistic:
      return "realistic";
    case NoiseLevel::kDefault:
      break;
  }
  return "default";
}

WheelMode parseWheelMode(const std::string& text) {
  if (text == "iwc") {
    return WheelMode::kInadmissible;
  }
  if (text == "awc") {
    return WheelMode::kAdmissible;
  }
  throw std::invalid_argument("unknown wheel mode '" + text + "' (expected iwc or awc)");
}

NoiseLevel parseNoiseLevel(const std::string& text) {
  if (text == "none") {
    return NoiseLevel::kNone;
  }
  if (text == "random") {
    return NoiseLevel::kRandom;
  }
  if (text == "default") {
    return NoiseLevel::kDefault;
  }
  if (text == "realistic") {
    return NoiseLevel::kRealistic;
  }
  throw std::invalid_argument("unknown noise level '" + text +
                              "' (expected default, realistic, random or none)");
}

}  // namespace omniloc
