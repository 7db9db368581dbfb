#pragma once
// One reading of every wheel module's encoders.

#include <array>

#include "omniloc/platform/platform.hpp"

namespace omniloc {

/// Cumulative wheel rotation and steering joint angle of each module at time t.
/// Units: seconds, radians. Entries past module_count are unused.
struct OdometrySample {
  double t_s = 0.0;
  int module_count = 0;
  std::array<double, kMaxModules> drive_rad{};  ///< cumulative wheel rotation, + rolls forward
  std::array<double, kMaxModules> steer_rad{};  ///< steering joint angle (before offset), CCW

  bool allFinite() const;
};

}  // namespace omniloc
