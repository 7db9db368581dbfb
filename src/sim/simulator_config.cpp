#include "omniloc/sim/simulator_config.hpp"

#include <cmath>
#include <stdexcept>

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
  if (!(odometry.variance_basis_m2_per_m >= 0.0) || !std::isfinite(odometry.variance_basis_m2_per_m)) {
    throw std::invalid_argument("simulator: odometry.variance_basis must be >= 0");
  }
  requirePerModule(odometry.radius_error, platform.moduleCount(), "odometry.radius_error");
  requirePerModule(odometry.steering_offset_error_rad, platform.moduleCount(),
                   "odometry.steering_offset_error");
}

std::string toString(WheelMode mode) { return mode == WheelMode::kAdmissible ? "awc" : "iwc"; }

std::string toString(NoiseLevel level) {
  switch (level) {
    case NoiseLevel::kNone:
      return "none";
    case NoiseLevel::kRandom:
      return "random";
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
  throw std::invalid_argument("unknown noise level '" + text + "' (expected default, random or none)");
}

}  // namespace omniloc
