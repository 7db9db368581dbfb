#pragma once
// The chord each wheel contact point travels over one sample, in the platform frame (eq. 2.6).

#include <Eigen/Core>

#include "omniloc/kinematics/odometry_sample.hpp"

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
ModuleChord moduleChord(const WheelModule& module, const OdometrySample& previous,
                        const OdometrySample& current, int index);

/// Eq. (2.6): the wheel path over a sample is an arc turning by dphi_i; its chord has length
/// ds_i * sinc(dphi_i / 2) and points along the mean steering angle phi_i + dphi_i / 2.
void computeWheelDisplacements(const Platform& platform, const OdometrySample& previous,
                               const OdometrySample& current, WheelDisplacements& out);

}  // namespace omniloc
