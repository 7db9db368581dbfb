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
}

/// sin(a)/a, with sinc(0) = 1.
inline double sinc(double a) {
  if (std::abs(a) < detail::kSeriesThreshold) {
    const double a2 = a * a;
    return 1.0 - a2 / 6.0 * (1.0 - a2 / 20.0);
  }
  return std::sin(a) / a;
}

/// d/da sinc(a) = (a cos a - sin a) / a^2, with value 0 at a = 0.
inline double sincDerivative(double a) {
  if (std::abs(a) < detail::kSeriesThreshold) {
    const double a2 = a * a;
    return -a / 3.0 * (1.0 - a2 / 10.0);
  }
  return (a * std::cos(a) - std::sin(a)) / (a * a);
}

}  // namespace omniloc
