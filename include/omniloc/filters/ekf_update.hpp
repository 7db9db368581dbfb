#pragma once
// The EKF measurement update shared by every filter: gain by solving, Joseph form, NIS gate.

#include <Eigen/Core>
#include <limits>

#include "omniloc/filters/small_ldlt.hpp"

namespace omniloc {

/// What a measurement update did. The innovation and its covariance are reported whether or
/// not the update was applied, so callers can log NIS or tune gates.
template <int N, int M>
struct EkfUpdate {
  Eigen::Matrix<double, M, 1> innovation = Eigen::Matrix<double, M, 1>::Zero();
  Eigen::Matrix<double, M, M> innovation_covariance = Eigen::Matrix<double, M, M>::Zero();
  double nis = 0.0;  ///< normalised innovation squared, nu^T S^-1 nu (chi-square, M dof)
  Eigen::Matrix<double, N, 1> correction = Eigen::Matrix<double, N, 1>::Zero();  ///< K nu
  Eigen::Matrix<double, N, M> gain = Eigen::Matrix<double, N, M>::Zero();        ///< K
  bool accepted = false;    ///< false: gated or S not positive definite; P untouched
  bool degenerate = false;  ///< S was not positive definite
};

/// Corrects the covariance P (N x N) with a linearised measurement of innovation `nu`
/// (already z - h(x), with any angle wrapped), Jacobian H and noise R. Returns the state
/// correction K nu for the caller to apply (so it can wrap angles). The gain comes from an LDL^T
/// solve of S = H P H^T + R (SmallLdlt), never an inverse; the covariance from the Joseph form
/// (I - K H) P (I - K H)^T + K R K^T, symmetrised, which stays positive semi-definite under
/// rounding. With gate_nis finite, an innovation whose NIS exceeds it is rejected.
///
/// This overload computes the gain from `P_gain` instead of P. Joseph's form is the covariance
/// for any gain, so P stays exact; this serves when P is built from noisy quantities (per-sample
/// distances) whose noise is correlated with the innovation, which would bias an optimal gain.
/// The NIS and gate use P.
template <int N, int M>
EkfUpdate<N, M> ekfUpdate(Eigen::Matrix<double, N, N>& P, const Eigen::Matrix<double, N, N>& P_gain,
                          const Eigen::Matrix<double, M, 1>& nu,
                          const Eigen::Matrix<double, M, N>& H,
                          const Eigen::Matrix<double, M, M>& R, double gate_nis) {
  EkfUpdate<N, M> out;
  out.innovation = nu;
  const Eigen::Matrix<double, M, N> HP = H * P;
  out.innovation_covariance = HP * H.transpose() + R;
  const SmallLdlt<M> S(out.innovation_covariance);
  if (!S.positive()) {
    out.degenerate = true;
    out.nis = std::numeric_limits<double>::infinity();
    return out;
  }
  out.nis = nu.dot(S.solve(nu));
  if (!(out.nis <= gate_nis)) {
    return out;
  }
  // K = P_g H^T S_g^-1, i.e. K^T = S_g^-1 (H P_g) with P_g and S_g symmetric.
  Eigen::Matrix<double, N, M> K;
  if (&P_gain == &P) {
    K = S.solve(HP).transpose();
  } else {
    const Eigen::Matrix<double, M, N> HPg = H * P_gain;
    const SmallLdlt<M> S_gain(HPg * H.transpose() + R);
    if (!S_gain.positive()) {
      out.degenerate = true;
      return out;
    }
    K = S_gain.solve(HPg).transpose();
  }
  out.correction = K * nu;
  out.gain = K;
  // Joseph's product (I - K H) P (I - K H)^T, associated so that no N x N x N product is formed:
  // X = (I - K H) P = P - K (H P), then X (I - K H)^T = X - (X H^T) K^T. With M < N this is
  // a few rank-M corrections instead of two dense N x N products.
  Eigen::Matrix<double, N, N> X = P;
  X.noalias() -= K * HP;
  const Eigen::Matrix<double, N, M> XHt = X * H.transpose();
  Eigen::Matrix<double, N, N> joseph = X;
  joseph.noalias() -= XHt * K.transpose();
  const Eigen::Matrix<double, N, M> KR = K * R;
  joseph.noalias() += KR * K.transpose();
  P = 0.5 * (joseph + joseph.transpose());
  out.accepted = true;
  return out;
}

/// The textbook update: the gain from P itself.
template <int N, int M>
EkfUpdate<N, M> ekfUpdate(Eigen::Matrix<double, N, N>& P, const Eigen::Matrix<double, M, 1>& nu,
                          const Eigen::Matrix<double, M, N>& H,
                          const Eigen::Matrix<double, M, M>& R,
                          double gate_nis = std::numeric_limits<double>::infinity()) {
  return ekfUpdate<N, M>(P, P, nu, H, R, gate_nis);
}

}  // namespace omniloc
