#pragma once
// Bounds from sampling theory for statistical tests.

#include <cmath>
#include <numeric>
#include <vector>

namespace omniloc::testing {

/// The sample mean of v (not empty).
inline double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

/// Quantile of the chi-square distribution with `dof` degrees of freedom at the standard
/// normal quantile z (Wilson-Hilferty; accurate to < 1 % for dof >= 30).
inline double chiSquareQuantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  const double c = 1.0 - a + z * std::sqrt(a);
  return dof * c * c * c;
}

/// z for a two-sided 99.9 % band: a correct model fails one such check in a thousand.
inline constexpr double kZ999 = 3.29;

}  // namespace omniloc::testing
