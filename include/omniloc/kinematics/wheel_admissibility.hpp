#pragma once
// How far the wheel modules are from an admissible configuration (thesis Section 2.1.3).

#include <Eigen/Core>
#include <array>

#include "omniloc/kinematics/steering_direction_cache.hpp"
#include "omniloc/platform/platform.hpp"

namespace omniloc {

/// RMS misalignment [rad] of the wheels against the nearest admissible configuration: one in
/// which every wheel axis passes through one instantaneous centre of rotation (or all are
/// parallel), so that some rigid motion lets every wheel roll without sliding sideways.
///
/// A wheel at p_i pointing along e_i = (cos phi_i, sin phi_i) rolls without side slip under the
/// twist xi = (vx, vy, omega) when n_i . v_i(xi) = 0, n_i = (-sin, cos), v_i = (vx - omega y_i,
/// vy + omega x_i). Row i of N is n_i^T d v_i / d xi with omega scaled by L, the RMS distance of
/// the contact points from the platform origin, so that a unit xi moves every wheel at about
/// unit speed. The configuration is admissible iff N has a null vector, and a wheel turned by a
/// small angle delta_i from it adds delta_i to row i's residual: sqrt(lambda_min(N^T N) / n) is
/// the RMS of the angles no rigid motion can absorb.
///
/// lambda_min is taken as det(A) / c2(A), A = N^T N and c2 the sum of A's principal 2x2 minors:
/// equal to lambda_min to first order when it is small against the other two eigenvalues (the
/// regime a tolerance test decides) and never above it. No trigonometry, no allocation.
/// Platforms whose motion leaves fewer than three independent rows (two modules, or all wheels
/// on one axle line) are always admissible: the result is 0.
///
/// The platform's geometry (contact points over L) is scaled once at construction, so the
/// per-interval call does only the 3x3 accumulation.
class WheelAdmissibility {
 public:
  explicit WheelAdmissibility(const Platform& platform);

  double misalignmentRad(const ModuleDirections& directions) const;

 private:
  int module_count_ = 0;
  std::array<Eigen::Vector2d, kMaxModules> p_over_length_{};  ///< contact points / L
};

}  // namespace omniloc
