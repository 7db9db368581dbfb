#pragma once
// The chord each wheel contact point travels over one sample, in the platform frame (eq. 2.6).

#include <Eigen/Core>

#include "omniloc/kinematics/odometry_sample.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/geometry/small_angle.hpp"
#include "omniloc/kinematics/steering_direction_cache.hpp"

namespace omniloc {

/// Stacked vector [d_1x, d_1y, ..., d_Nx, d_Ny], fixed size and zero past 2N, so the solvers'
/// products have compile-time sizes (unrolled, no heap allocation).
using StackedDisplacement = Eigen::Matrix<double, 2 * kMaxModules, 1>;

/// Per-module chord and its sensitivity to the wheel's rolled distance.
struct WheelDisplacements {
  int module_count = 0;
  StackedDisplacement d;  ///< chords [m]: d_i = ds_i * lambda_i * (cos phibar_i, sin phibar_i)
  /// d(d_i)/d(ds_i) = lambda_i * (cos phibar_i, sin phibar_i), stacked like d.
  StackedDisplacement direction;
  std::array<double, kMaxModules> rolled_m{};  ///< ds_i = r_i * (drive_i(k+1) - drive_i(k))
};

/// Module angle in the platform frame from the joint reading (fixed modules: their offset).
double moduleAngle(const WheelModule& module, double steer_reading_rad);

/// One module's rolled distance ds_i and chord direction lambda_i (cos phibar_i, sin phibar_i).
struct ModuleChord {
  double rolled_m;
  double ux;
  double uy;
};
/// Uses and updates `directions`: with an unchanged steering reading no trigonometry is needed.
/// Inline: it is the inner loop of every odometry sample.
inline ModuleChord moduleChord(const WheelModule& module, const OdometrySample& previous,
                        const OdometrySample& current, int i,
                        SteeringDirectionCache& directions) {
  const double rolled = module.wheel_radius_m * (current.drive_rad[i] - previous.drive_rad[i]);
  const UnitDirection start = directions.direction(module, i, previous.steer_rad[i]);
  if (!module.steerable || current.steer_rad[i] == previous.steer_rad[i]) {
    return {rolled, start.cos, start.sin};  // dphi = 0: the chord is the arc, lambda = 1
  }
  // The chord points along the mean angle phi_start + dphi/2, and the end direction (kept for
  // the next sample) is phi_start + dphi: both are the start direction rotated by the half-angle,
  // once and twice, with the half-angle's sin/cos from a series. The steering offset cancels in
  // dphi.
  const double dphi = angleDifference(current.steer_rad[i], previous.steer_rad[i]);
  const ArcTerms half = arcTerms(0.5 * dphi);
  const UnitDirection mean{half.cos * start.cos - half.sin * start.sin,
                           half.sin * start.cos + half.cos * start.sin};
  directions.storeRotated(i, current.steer_rad[i],
                          {half.cos * mean.cos - half.sin * mean.sin,
                           half.sin * mean.cos + half.cos * mean.sin});
  return {rolled, half.sinc * mean.cos, half.sinc * mean.sin};
}

/// Eq. (2.6): the wheel path over a sample is an arc turning by dphi_i; its chord has length
/// ds_i * sinc(dphi_i / 2) and points along the mean steering angle phi_i + dphi_i / 2.
void computeWheelDisplacements(const Platform& platform, const OdometrySample& previous,
                               const OdometrySample& current, WheelDisplacements& out);

}  // namespace omniloc
