#pragma once
// Central-difference Jacobians and a matcher that prints both sides, for every analytic
// Jacobian in the project.

#include <gtest/gtest.h>

#include <Eigen/Core>

namespace omniloc::testing {

/// d f / d x at x by central differences, f: R^N -> R^M.
template <int M, int N, typename F>
Eigen::Matrix<double, M, N> numericalJacobian(F&& f, const Eigen::Matrix<double, N, 1>& x,
                                              double step = 1e-6) {
  Eigen::Matrix<double, M, N> J;
  for (int j = 0; j < N; ++j) {
    Eigen::Matrix<double, N, 1> plus = x;
    Eigen::Matrix<double, N, 1> minus = x;
    plus(j) += step;
    minus(j) -= step;
    J.col(j) = (f(plus) - f(minus)) / (2.0 * step);
  }
  return J;
}

template <typename A, typename B>
::testing::AssertionResult matricesNear(const A& actual, const B& expected, double tolerance) {
  const double error = (actual - expected).cwiseAbs().maxCoeff();
  if (error <= tolerance) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "max |difference| " << error << " > " << tolerance
                                       << "\nactual:\n" << actual << "\nexpected:\n" << expected;
}

}  // namespace omniloc::testing
