#pragma once
// The rigid motion of the plane between two sets of matched points (thesis 5.7, eqs. 5.5-5.8):
// orthogonal Procrustes for the start, then Gauss-Newton on the matrix-weighted cost.
//
// Frames. Frame a holds the points p_a (the thesis's B, e.g. the map's world positions), frame b
// the same points p_b (the thesis's A, e.g. triangulated in the platform frame). The result is
// T_a_b: p_a = R_a_b p_b + t_a_b (the thesis's B = A R^T + 1 t^T + E).

#include <Eigen/Core>
#include <vector>

#include "omniloc/geometry/pose2.hpp"

namespace omniloc {

/// One matched point, seen in both frames, with the covariance of each sighting [m, m^2].
struct PointPair {
  Eigen::Vector2d p_a = Eigen::Vector2d::Zero();
  Eigen::Vector2d p_b = Eigen::Vector2d::Zero();
  Eigen::Matrix2d C_a = Eigen::Matrix2d::Zero();  ///< may be 0 when C_b is positive definite
  Eigen::Matrix2d C_b = Eigen::Matrix2d::Zero();
};

/// The unweighted least-squares T_a_b (5.6)-(5.7): both sets centred (rows of A* in frame b,
/// of B* in frame a), S = A*^T B* = U D V^T (2 x 2), R = V diag(1, det(V U^T)) U^T, so that
/// det R = +1 even when the best orthogonal matrix is a reflection; t = mean_a - R mean_b. Throws
/// std::invalid_argument when the pose is not determined (see requireRegistrable).
Pose2 procrustes(const std::vector<PointPair>& pairs);

struct RegistrationOptions {
  int max_iterations = 20;
  /// Converged when the Gauss-Newton step is below these [m, rad].
  double step_tolerance_m = 1e-10;
  double step_tolerance_rad = 1e-12;
};

struct Registration {
  Pose2 T_a_b;
  /// Covariance of (x, y, psi) of T_a_b, (J^T W J)^-1 at the solution [m^2, m rad, rad^2].
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  /// sum eps_i^T W_i eps_i at the solution: chi-square with 2 n - 3 dof when the covariances
  /// are right and the points matched.
  double cost = 0.0;
  int dof = 0;
  int iterations = 0;  ///< Gauss-Newton steps taken
  bool converged = false;
};

/// T_a_b that minimises (5.8) by Gauss-Newton from procrustes(). The cost is the thesis's,
/// sum eps_i^T W_i eps_i with eps_i = p_a_i - R p_b_i - t and W_i = (C_a_i + R C_b_i R^T)^-1;
/// it is evaluated in frame b, as r_i = R^T eps_i = R^T (p_a_i - t) - p_b_i with weight
/// M_i = R^T W_i R = (R^T C_a_i R + C_b_i)^-1 (the same number). In frame b the weight does not
/// depend on R when C_a_i is isotropic (a surveyed map), so Gauss-Newton minimises the cost
/// exactly; otherwise M_i is re-evaluated at each iterate and held during the step.
/// Throws std::invalid_argument when the pose is not determined or an M_i does not exist.
Registration registerPoints(const std::vector<PointPair>& pairs,
                            const RegistrationOptions& options = {});

/// Throws std::invalid_argument, saying why, unless the pairs determine a planar pose: at least
/// two pairs, finite values, and the points of each frame not all at one place (spread above
/// 1e-9 m). Collinear points (two points always are) do determine a pose in the plane: the
/// line's direction gives the rotation, so they are accepted.
void requireRegistrable(const std::vector<PointPair>& pairs);

/// One pair's residual in frame b, r = R^T (p_a - t) - p_b at T_a_b = (t, R), and if asked its
/// Jacobian d r / d (x, y, psi) of T_a_b (2 x 3).
Eigen::Vector2d registrationResidual(const Pose2& T_a_b, const PointPair& pair,
                                     Eigen::Matrix<double, 2, 3>* J_r_pose = nullptr);

}  // namespace omniloc
