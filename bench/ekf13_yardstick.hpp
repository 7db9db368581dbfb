#pragma once
// The landmark update's yardstick (bench/augmented_filter_bench.cpp, and the stereo workload's
// in bench/stereo_workload_bench.cpp): pose + 5 landmarks in a fixed 13 x 13 covariance, one
// 2-D landmark update (selection H) by the project's fixed-size ekfUpdate (LDL^T gain, Joseph
// form).

#include <Eigen/Core>

#include "omniloc/filters/ekf_update.hpp"

namespace omniloc::bench {

class FixedSizeEkf13 {
 public:
  using Matrix13d = Eigen::Matrix<double, 13, 13>;
  using Vector13d = Eigen::Matrix<double, 13, 1>;

  /// A dense, well-conditioned covariance (Eigen's Random(), as the first version had it).
  static Matrix13d denseCovariance() {
    const Matrix13d A = Matrix13d::Random();
    return A * A.transpose() * 1e-3 + Matrix13d::Identity() * 1e-3;
  }

  explicit FixedSizeEkf13(const Matrix13d& P0) : P0_(P0), P_(P0) {}

  /// One 2-D update of the next landmark (they take turns).
  void landmarkUpdate() {
    Eigen::Matrix<double, 2, 13> H = Eigen::Matrix<double, 2, 13>::Zero();
    H.block<2, 2>(0, 3 + 2 * i_).setIdentity();
    const Eigen::Vector2d nu = Eigen::Vector2d(0.001, -0.001) - H * x_;
    const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 1e-4;
    const EkfUpdate<13, 2> u = ekfUpdate<13, 2>(P_, nu, H, R);
    x_ += u.correction;
    i_ = (i_ + 1) % 5;
    if (P_(0, 0) < 1e-6) {
      P_ = P0_;  // keep the numbers from collapsing over millions of updates
    }
  }

  const Vector13d& state() const { return x_; }
  const Matrix13d& covariance() const { return P_; }

 private:
  Matrix13d P0_;
  Matrix13d P_;
  Vector13d x_ = Vector13d::Zero();
  int i_ = 0;
};

}  // namespace omniloc::bench
