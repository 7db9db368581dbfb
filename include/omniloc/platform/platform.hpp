#pragma once
// The platform model: N >= 2 wheel modules on a rigid chassis.

#include <optional>
#include <string>
#include <vector>

#include "omniloc/platform/wheel_module.hpp"

namespace omniloc {

/// Most wheel modules a platform may have. Per-sample work uses fixed-capacity Eigen storage of
/// this size, so no heap allocation happens after construction.
inline constexpr int kMaxModules = 8;

/// Half wheel bases of a four-module rectangle in the thesis's numbering (thesis-model.md):
/// WM1 = (+l, -w), WM2 = (+l, +w), WM3 = (-l, +w), WM4 = (-l, -w).
struct RectangleGeometry {
  double half_length_m = 0.0;  ///< l
  double half_width_m = 0.0;   ///< w
};

struct Platform {
  std::string name = "custom";
  std::vector<WheelModule> modules;

  int moduleCount() const { return static_cast<int>(modules.size()); }

  /// Throws std::invalid_argument naming the module and field when the model is unusable:
  /// fewer than 2 or more than kMaxModules modules, non-positive radius or resolution, non-finite
  /// numbers, or contact points that leave the planar motion unobservable.
  void validate() const;

  /// The four-module rectangle (l, w) when the modules are laid out as the thesis numbers them
  /// (within 1e-9 m); std::nullopt otherwise. The averaging solution (2.5) needs this.
  std::optional<RectangleGeometry> rectangle() const;
};

/// The thesis's reference platform: four steered modules WM1..WM4 on a 2l x 2w rectangle, with
/// l = 0.25 m, w = 0.20 m, wheel radius 0.05 m (the thesis gives none of the three; these fit a
/// lab platform of about 0.6 m x 0.5 m), 500-period encoders, drive gear 30, steer gear 127.5.
Platform thesisPlatform();

/// A rectangle platform with the thesis's numbering and encoders, any size.
Platform rectanglePlatform(double half_length_m, double half_width_m, double wheel_radius_m);

/// A differential drive: two fixed modules at (0, +-half_track) pointing forward.
Platform differentialDrivePlatform(double half_track_m, double wheel_radius_m);

}  // namespace omniloc
