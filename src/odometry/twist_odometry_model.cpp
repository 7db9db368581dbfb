#include "omniloc/odometry/twist_odometry_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace omniloc {

namespace {

void requireNonNegative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("twist odometry: ") + name +
                                " must be finite and >= 0");
  }
}

}  // namespace

void validate(const TwistParameters& p) {
  if (!(p.scale_linear > 0.0) || !std::isfinite(p.scale_linear)) {
    throw std::invalid_argument("twist odometry: scale (linear) must be finite and > 0");
  }
  if (!(p.scale_angular > 0.0) || !std::isfinite(p.scale_angular)) {
    throw std::invalid_argument("twist odometry: scale (angular) must be finite and > 0");
  }
  if (!std::isfinite(p.latency_s) || std::abs(p.latency_s) > 10.0) {
    throw std::invalid_argument("twist odometry: latency must be finite, within +-10 s");
  }
  requireNonNegative(p.scale_angular_std, "scale_angular_std");
  requireNonNegative(p.latency_std_s, "latency_std");
  requireNonNegative(p.noise.variance_long_m2_per_m, "variance_long");
  requireNonNegative(p.noise.variance_lat_m2_per_m, "variance_lat");
  requireNonNegative(p.noise.variance_heading_per_rad, "variance_heading_per_rad");
  requireNonNegative(p.noise.variance_heading_per_m, "variance_heading_per_m");
}

OdometryIncrement twistIncrement(const TwistParameters& p, const TwistSample& held, double dt_s) {
  OdometryIncrement out;
  const double dx = p.scale_linear * held.vx_mps * dt_s;
  const double dy = p.scale_linear * held.vy_mps * dt_s;
  const double dpsi = p.scale_angular * held.omega_radps * dt_s;
  out.increment = {dx, dy, dpsi};
  out.drift_jacobian_s = Eigen::Vector3d(0.0, 0.0, -dpsi);
  const double ds = std::sqrt(dx * dx + dy * dy);
  const double turned = std::abs(dpsi);
  out.covariance.diagonal() << p.noise.variance_long_m2_per_m * ds,
      p.noise.variance_lat_m2_per_m * ds,
      p.noise.variance_heading_per_rad * turned + p.noise.variance_heading_per_m * ds;
  return out;
}

void addLatencyUncertainty(const TwistParameters& p, const TwistSample& held,
                           const TwistSample& next, OdometryIncrement& increment) {
  const double var = p.latency_std_s * p.latency_std_s;
  if (var == 0.0) {
    return;
  }
  const Eigen::Vector3d change(p.scale_linear * (next.vx_mps - held.vx_mps),
                               p.scale_linear * (next.vy_mps - held.vy_mps),
                               p.scale_angular * (next.omega_radps - held.omega_radps));
  increment.covariance.diagonal() += var * change.cwiseAbs2();
}

}  // namespace omniloc
