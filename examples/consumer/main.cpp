// The smallest use of omniloc from another project: an Estimator on the thesis's platform fed
// a second of wheel and gyro samples (driving straight at 0.2 m/s), its pose printed.

#include <cmath>
#include <cstdio>

#include "omniloc/estimator/estimator.hpp"

int main() {
  using namespace omniloc;
  const Platform platform = thesisPlatform();
  FusionSettings settings;
  settings.use_tracker = false;
  settings.drift_from_standstill = false;
  Estimator estimator(OdometryModel(platform, KinematicsMethod::kLeastSquares, {}), settings,
                      std::nullopt, Pose2(0.0, 0.0, 0.0));
  const double rate_hz = 125.0;
  const double speed_mps = 0.2;
  for (int k = 0; k <= 125; ++k) {
    const double t = k / rate_hz;
    OdometrySample sample;
    sample.t_s = t;
    sample.module_count = platform.moduleCount();
    for (int i = 0; i < sample.module_count; ++i) {
      sample.drive_rad[i] = speed_mps * t / platform.modules[i].wheel_radius_m;  // forward
      sample.steer_rad[i] = 0.0;
    }
    estimator.addGyro({t, 0.0});
    estimator.addOdometry(sample);
  }
  const Pose2& pose = estimator.pose();
  std::printf("x %.4f m, y %.4f m, psi %.4f rad, std_x %.2e m\n", pose.x(), pose.y(),
              pose.heading(), std::sqrt(estimator.covariance()(0, 0)));
  // 0.2 m/s for one second: 0.2 m straight ahead.
  return std::abs(pose.x() - 0.2) < 1e-3 && std::abs(pose.y()) < 1e-6 ? 0 : 1;
}
