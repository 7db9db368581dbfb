#pragma once
// One reading of a robot's velocity odometry (robots that log v and omega, not wheel encoders).

namespace omniloc {

/// The platform-frame twist a robot logs [m/s, m/s, rad/s] (x forward, y left, omega CCW),
/// stamped at t_s [s]. It holds from t_s until the next reading (zero-order hold), whatever the
/// interval's length.
struct TwistSample {
  double t_s = 0.0;
  double vx_mps = 0.0;
  double vy_mps = 0.0;
  double omega_radps = 0.0;
};

}  // namespace omniloc
