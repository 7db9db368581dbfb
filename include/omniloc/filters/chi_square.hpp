#pragma once
// Chi-square quantiles for innovation gates.

namespace omniloc {

/// Quantile of the standard normal distribution (Acklam's rational approximation refined by
/// one Halley step; relative error below 1e-12). p in (0, 1).
double normalQuantile(double p);

/// Quantile of the chi-square distribution with `dof` degrees of freedom at probability p:
/// exact for 1 and 2 degrees of freedom, Wilson-Hilferty otherwise (below 1 % error for
/// p in [0.9, 0.9999] and dof >= 3).
double chiSquareQuantile(int dof, double p);

}  // namespace omniloc
