#pragma once
// One independently steered and driven wheel module.

#include <Eigen/Core>
#include <string>

namespace omniloc {

/// Geometry and encoders of one wheel module. Platform frame: x forward, y left.
struct WheelModule {
  std::string name;                                   ///< e.g. "WM1"
  Eigen::Vector2d p_contact_in_platform{0.0, 0.0};    ///< wheel-floor contact point [m]
  double wheel_radius_m = 0.05;                       ///< nominal rolling radius [m]
  int drive_encoder_periods = 500;                    ///< encoder periods per motor revolution
  double drive_gear_ratio = 30.0;                     ///< motor revolutions per wheel revolution
  int steer_encoder_periods = 500;                    ///< encoder periods per motor revolution
  double steer_gear_ratio = 127.5;                    ///< motor revolutions per steering revolution
  double steering_offset_rad = 0.0;  ///< module angle in platform = steer reading + offset
  bool steerable = true;             ///< false: a fixed wheel (steer reading is ignored)

  /// Wheel rotation per encoder period [rad].
  double driveQuantumRad() const;
  /// Steering rotation per encoder period [rad].
  double steerQuantumRad() const;
};

}  // namespace omniloc
