#pragma once
// The unit direction of each module's wheel, remembered between samples.

#include <array>
#include <cstdint>

#include "omniloc/platform/platform.hpp"

namespace omniloc {

/// Unit vector (cos phi, sin phi) of a module angle phi, platform frame.
struct UnitDirection {
  double cos = 1.0;
  double sin = 0.0;
};

/// One direction per module (entries past the module count unused).
using ModuleDirections = std::array<UnitDirection, kMaxModules>;

/// Remembers, per module, the steering reading last seen and the direction it gives, so the
/// per-sample path needs no library trigonometry: a sample whose steering did not move reuses
/// the direction, and one whose steering moved by dphi rotates it (the caller has the half-angle
/// terms already). Keyed by the reading's exact value, so a skipped or rejected sample can never
/// leave a stale direction in use. Rotated directions carry rounding of about 1e-16 per step;
/// after kMaxChainedRotations the direction is recomputed from the reading, which bounds the
/// accumulated error near 1e-14.
class SteeringDirectionCache {
 public:
  static constexpr std::uint32_t kMaxChainedRotations = 256;

  /// Direction of module i at the given steering joint reading [rad]: cached, or one sincos.
  UnitDirection direction(const WheelModule& module, int i, double steer_reading_rad) {
    if (!valid_[i] || reading_rad_[i] != steer_reading_rad) {
      recompute(module, i, steer_reading_rad);
    }
    return direction_[i];
  }

  /// Records the direction of module i at a new reading, obtained by rotating the previous one.
  void storeRotated(int i, double steer_reading_rad, UnitDirection direction) {
    direction_[i] = direction;
    reading_rad_[i] = steer_reading_rad;
    ++chained_[i];
    valid_[i] = chained_[i] < kMaxChainedRotations;  // invalid: recomputed exactly on next use
  }

  /// The direction of every module at the reading last seen (after an increment: its end).
  const ModuleDirections& latest() const { return direction_; }

 private:
  void recompute(const WheelModule& module, int i, double steer_reading_rad);

  std::array<double, kMaxModules> reading_rad_{};
  ModuleDirections direction_{};
  std::array<std::uint32_t, kMaxModules> chained_{};
  std::array<bool, kMaxModules> valid_{};
};

}  // namespace omniloc
