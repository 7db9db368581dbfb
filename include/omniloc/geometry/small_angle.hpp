#pragma once
// Functions with removable singularities at zero, evaluated stably near it.
//
// sinc(a) = sin(a)/a is the arc factor of the thesis: the ratio of the chord to the arc of a
// circle segment subtending an angle 2a. Eq. (2.6) uses it per wheel (lambda_i = sinc(dphi_i/2)),
// eq. (2.8) for the platform (sinc(dpsi/2)). Below the switch-over the Taylor series is used; it is
// exact to double precision there because the first omitted term is below 1e-17.

#include <cmath>

namespace omniloc {

namespace detail {
inline constexpr double kSeriesThreshold = 1e-3;
/// Below this the sin/cos series through a^7 and a^6 are exact to double precision: the first
/// omitted terms (a^9/9!, a^8/8!) are below 2e-17 relative. Per-sample half-angles are smaller
/// (0.012 rad for a module steering at 3 rad/s at 125 Hz).
inline constexpr double kSinCosSeriesThreshold = 0.03;
}  // namespace detail

/// sin(a)/a, with sinc(0) = 1.
inline double sinc(double a) {
  if (std::abs(a) < detail::kSeriesThreshold) {
    const double a2 = a * a;
    return 1.0 + a2 * (-1.0 / 6.0 + a2 * (1.0 / 120.0));
  }
  return std::sin(a) / a;
}

/// sin, cos and sinc of one (usually small) angle: the half-angles of eqs. (2.6) and (2.8).
struct ArcTerms {
  double sin;
  double cos;
  double sinc;
};

/// Series below 0.03 rad (a per-sample half-angle almost always is), std::sin/std::cos above.
/// Saves the library calls in the per-sample path without losing precision.
inline ArcTerms arcTerms(double a) {
  if (std::abs(a) >= detail::kSinCosSeriesThreshold) {
    const double s = std::sin(a);
    return {s, std::cos(a), s / a};
  }
  // Horner form with constant coefficients: multiplications only (a division by a literal is
  // not turned into a multiplication without -ffast-math, and chained divisions cost more
  // than the library call they replace).
  constexpr double s1 = -1.0 / 6.0, s2 = 1.0 / 120.0, s3 = -1.0 / 5040.0;
  constexpr double c1 = -1.0 / 2.0, c2 = 1.0 / 24.0, c3 = -1.0 / 720.0;
  const double a2 = a * a;
  const double sinc_a = 1.0 + a2 * (s1 + a2 * (s2 + a2 * s3));
  const double cos_a = 1.0 + a2 * (c1 + a2 * (c2 + a2 * c3));
  return {a * sinc_a, cos_a, sinc_a};
}

/// d/da sinc(a) = (a cos a - sin a) / a^2, with value 0 at a = 0.
inline double sincDerivative(double a) {
  if (std::abs(a) < detail::kSeriesThreshold) {
    const double a2 = a * a;
    return a * (-1.0 / 3.0 + a2 * (1.0 / 30.0));
  }
  return (a * std::cos(a) - std::sin(a)) / (a * a);
}

}  // namespace omniloc
