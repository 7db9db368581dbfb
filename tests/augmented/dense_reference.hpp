#pragma once
// A textbook dense augmented EKF for the tests: every increment applied at once with full
// F and G matrices, and the update with an explicit dense H. Slow and plain on purpose: the
// filter's deferred, block-wise arithmetic is checked against it.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "omniloc/filters/augmented_filter.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/odometry/pose_propagation.hpp"

namespace omniloc::testing {

struct DenseAugmented {
  Eigen::VectorXd x;  ///< [x, y, psi, l_1, ..., l_n]
  Eigen::MatrixXd P;

  Eigen::Index landmarks() const { return (x.size() - 3) / 2; }
  Pose2 pose() const { return {x(0), x(1), x(2)}; }

  /// One increment, step by step: f and its Jacobians from the single-step composite exp(u).
  void predict(const Increment2& u, const Eigen::Matrix3d& Q_u) {
    const Eigen::Index N = x.size();
    Eigen::Matrix3d J_delta_increment;
    const Pose2 delta = propagatePose(Pose2(), u, nullptr, &J_delta_increment);
    Eigen::MatrixXd F = Eigen::MatrixXd::Zero(N, N);
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(N, 3);
    Eigen::Matrix3d F_pose;
    Eigen::Matrix3d G_pose;
    const Pose2 next = composePoseWithIncrement(pose(), delta, &F_pose, &G_pose);
    F.topLeftCorner<3, 3>() = F_pose;
    G.topRows<3>() = G_pose * J_delta_increment;
    for (Eigen::Index i = 0; i < landmarks(); ++i) {
      Eigen::Matrix2d F_l;
      Eigen::Matrix<double, 2, 3> J_l_delta;
      x.segment<2>(3 + 2 * i) =
          landmarkAfterIncrement(x.segment<2>(3 + 2 * i), delta, &F_l, &J_l_delta);
      F.block<2, 2>(3 + 2 * i, 3 + 2 * i) = F_l;
      G.block<2, 3>(3 + 2 * i, 0) = J_l_delta * J_delta_increment;
    }
    x.head<3>() = next.vector();
    P = F * P * F.transpose() + G * Q_u * G.transpose();
  }

  /// The textbook update P - K S K^T with a dense H (N columns).
  void update(const Eigen::Vector2d& nu, const Eigen::MatrixXd& H, const Eigen::Matrix2d& R) {
    const Eigen::Matrix2d S = H * P * H.transpose() + R;
    const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
    x += K * nu;
    x(2) = wrapAngle(x(2));
    P = P - K * S * K.transpose();
  }
};

/// The filter's state at stateTime() as the dense reference holds it.
inline DenseAugmented denseOf(const AugmentedFilter& f) {
  DenseAugmented d;
  d.x.resize(f.dimension());
  d.x.head<3>() = f.flushedPose().vector();
  for (std::size_t i = 0; i < f.landmarkCount(); ++i) {
    d.x.segment<2>(3 + 2 * static_cast<Eigen::Index>(i)) = f.landmark(i).p_platform;
  }
  d.P = f.covariance();
  return d;
}

}  // namespace omniloc::testing
