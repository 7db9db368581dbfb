#pragma once
// LDL^T of a small fixed-size symmetric positive definite matrix: the innovation covariance.

#include <Eigen/Core>

namespace omniloc {

/// S = L D L^T without pivoting, for the M x M innovation covariance of an EKF update (M a
/// measurement's few dimensions). Eigen's LDLT pivots and solves a many-column right-hand side
/// through its blocked triangular solver, which packs the operands: for a 2 x 2 S and a 2 x 6
/// right-hand side that costs more than the rest of the update. Without pivoting the factorisation
/// of a symmetric positive definite matrix is stable (it is Cholesky's without the square roots),
/// and the loops below are over compile-time bounds, so they unroll. positive() is false when a
/// pivot is not > 0 (S not positive definite, or not finite): the caller must not solve then.
template <int M>
class SmallLdlt {
 public:
  explicit SmallLdlt(const Eigen::Matrix<double, M, M>& S) {
    L_.setIdentity();
    for (int j = 0; j < M; ++j) {
      double d = S(j, j);
      for (int k = 0; k < j; ++k) {
        d -= L_(j, k) * L_(j, k) * D_(k);
      }
      D_(j) = d;
      if (!(d > 0.0)) {
        positive_ = false;
        return;
      }
      for (int i = j + 1; i < M; ++i) {
        double l = S(i, j);
        for (int k = 0; k < j; ++k) {
          l -= L_(i, k) * L_(j, k) * D_(k);
        }
        L_(i, j) = l / d;
      }
    }
  }

  bool positive() const { return positive_; }
  const Eigen::Matrix<double, M, 1>& pivots() const { return D_; }

  /// S^-1 B, column by column: forward substitution, scaling by D^-1, back substitution.
  template <int C>
  Eigen::Matrix<double, M, C> solve(const Eigen::Matrix<double, M, C>& B) const {
    Eigen::Matrix<double, M, C> X = B;
    for (int i = 1; i < M; ++i) {
      for (int k = 0; k < i; ++k) {
        X.row(i) -= L_(i, k) * X.row(k);
      }
    }
    for (int i = 0; i < M; ++i) {
      X.row(i) /= D_(i);
    }
    for (int i = M - 2; i >= 0; --i) {
      for (int k = i + 1; k < M; ++k) {
        X.row(i) -= L_(k, i) * X.row(k);
      }
    }
    return X;
  }

 private:
  Eigen::Matrix<double, M, M> L_;
  Eigen::Matrix<double, M, 1> D_ = Eigen::Matrix<double, M, 1>::Zero();
  bool positive_ = true;
};

}  // namespace omniloc
