#pragma once
// Pose integration with constant curvature (eqs. 2.8-2.10) and its Jacobians (3.10-3.11).

#include <Eigen/Core>

#include "omniloc/geometry/increment2.hpp"

namespace omniloc {

/// x_{k+1} = x_k + R(psi_k + dpsi/2) * sinc(dpsi/2) * (dPx, dPy), psi_{k+1} = psi_k + dpsi.
/// Optional Jacobians are with respect to the state (x, y, psi) and the increment
/// (dPx, dPy, dpsi). Any output pointer may be null.
Pose2 propagatePose(const Pose2& T_world_platform, const Increment2& increment,
                    Eigen::Matrix3d* J_pose_pose = nullptr,
                    Eigen::Matrix3d* J_pose_increment = nullptr);

/// P_{k+1} = Jx P_k Jx^T + Ju C_inc Ju^T (eq. 3.8), symmetrised. Jx and Ju must have the forms
/// propagatePose gives them (Jx: identity but for the heading column (-dy, dx, 1), eq. 3.10;
/// Ju: last row (0, 0, 1), eq. 3.11): the products are evaluated as the rank-two update and
/// the 2 x 2 blocks those forms allow.
Eigen::Matrix3d propagateCovariance(const Eigen::Matrix3d& P, const Eigen::Matrix3d& J_pose_pose,
                                    const Eigen::Matrix3d& J_pose_increment,
                                    const Eigen::Matrix3d& C_increment);

}  // namespace omniloc
