#include "omniloc/platform/platform.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

double WheelModule::driveQuantumRad() const {
  return 2.0 * kPi / (drive_encoder_periods * drive_gear_ratio);
}

double WheelModule::steerQuantumRad() const {
  return 2.0 * kPi / (steer_encoder_periods * steer_gear_ratio);
}

namespace {

void require(bool ok, const WheelModule& module, const char* field, const char* what) {
  if (!ok) {
    throw std::invalid_argument("platform module '" + module.name + "': " + field + " " + what);
  }
}

void validateModule(const WheelModule& m) {
  require(m.p_contact_in_platform.allFinite(), m, "position", "must be finite");
  require(std::isfinite(m.wheel_radius_m) && m.wheel_radius_m > 0.0, m, "wheel_radius",
          "must be a positive number of metres");
  require(m.drive_encoder_periods > 0, m, "drive_encoder_periods", "must be positive");
  require(m.steer_encoder_periods > 0, m, "steer_encoder_periods", "must be positive");
  require(std::isfinite(m.drive_gear_ratio) && m.drive_gear_ratio > 0.0, m, "drive_gear_ratio",
          "must be positive");
  require(std::isfinite(m.steer_gear_ratio) && m.steer_gear_ratio > 0.0, m, "steer_gear_ratio",
          "must be positive");
  require(std::isfinite(m.steering_offset_rad), m, "steering_offset", "must be finite");
}

}  // namespace

void Platform::validate() const {
  const int n = moduleCount();
  if (n < 2 || n > kMaxModules) {
    throw std::invalid_argument("platform '" + name + "' has " + std::to_string(n) +
                                " wheel modules; omniloc supports 2 to " +
                                std::to_string(kMaxModules));
  }
  for (const WheelModule& m : modules) {
    validateModule(m);
  }
  // Two distinct contact points make M^T M of (2.2) invertible: the rotation is observable.
  double max_separation = 0.0;
  for (const WheelModule& a : modules) {
    for (const WheelModule& b : modules) {
      max_separation =
          std::max(max_separation, (a.p_contact_in_platform - b.p_contact_in_platform).norm());
    }
  }
  if (max_separation < 1e-3) {
    throw std::invalid_argument("platform '" + name +
                                "': wheel contact points coincide; rotation is unobservable");
  }
}

std::optional<RectangleGeometry> Platform::rectangle() const {
  if (moduleCount() != 4) {
    return std::nullopt;
  }
  const double l = modules[0].p_contact_in_platform.x();
  const double w = -modules[0].p_contact_in_platform.y();
  if (l <= 0.0 || w <= 0.0) {
    return std::nullopt;
  }
  const Eigen::Vector2d expected[4] = {{l, -w}, {l, w}, {-l, w}, {-l, -w}};
  for (int i = 0; i < 4; ++i) {
    if ((modules[i].p_contact_in_platform - expected[i]).norm() > 1e-9) {
      return std::nullopt;
    }
  }
  return RectangleGeometry{l, w};
}

Platform rectanglePlatform(double half_length_m, double half_width_m, double wheel_radius_m) {
  Platform platform;
  platform.name = "rectangle";
  const Eigen::Vector2d positions[4] = {{half_length_m, -half_width_m},
                                        {half_length_m, half_width_m},
                                        {-half_length_m, half_width_m},
                                        {-half_length_m, -half_width_m}};
  for (int i = 0; i < 4; ++i) {
    WheelModule m;
    m.name = "WM" + std::to_string(i + 1);
    m.p_contact_in_platform = positions[i];
    m.wheel_radius_m = wheel_radius_m;
    platform.modules.push_back(m);
  }
  return platform;
}

Platform thesisPlatform() {
  Platform platform = rectanglePlatform(0.25, 0.20, 0.05);
  platform.name = "thesis";
  return platform;
}

Platform differentialDrivePlatform(double half_track_m, double wheel_radius_m) {
  Platform platform;
  platform.name = "differential";
  const char* names[2] = {"right", "left"};
  const double ys[2] = {-half_track_m, half_track_m};
  for (int i = 0; i < 2; ++i) {
    WheelModule m;
    m.name = names[i];
    m.p_contact_in_platform = {0.0, ys[i]};
    m.wheel_radius_m = wheel_radius_m;
    m.steerable = false;
    platform.modules.push_back(m);
  }
  return platform;
}

}  // namespace omniloc
