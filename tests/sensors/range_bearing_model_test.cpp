#include "omniloc/sensors/range_bearing_model.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "omniloc/filters/measurement_model.hpp"
#include "omniloc/geometry/angle.hpp"
#include "support/numerical_jacobian.hpp"

namespace omniloc {

TEST(RangeBearing, HandWorkedGeometry) {
  // Platform at (1, 1) facing +y; sensor 0.5 m ahead, turned 90 deg left (facing -x).
  const Pose2 T_world_platform(1.0, 1.0, kPi / 2);
  const Pose2 T_platform_sensor(0.5, 0.0, kPi / 2);
  // The sensor sits at (1, 1.5); a landmark at (-2, 1.5) is 3 m straight along its boresight.
  const Eigen::Vector2d z =
      predictRangeBearing(T_world_platform, T_platform_sensor, Eigen::Vector2d(-2.0, 1.5));
  EXPECT_NEAR(z.x(), 3.0, 1e-12);
  EXPECT_NEAR(z.y(), 0.0, 1e-12);
  // One to the sensor's left (-y in the world) is at bearing +90 deg.
  const Eigen::Vector2d left =
      predictRangeBearing(T_world_platform, T_platform_sensor, Eigen::Vector2d(1.0, -0.5));
  EXPECT_NEAR(left.x(), 2.0, 1e-12);
  EXPECT_NEAR(left.y(), kPi / 2, 1e-12);
}

TEST(RangeBearing, JacobianMatchesNumerical) {
  const Pose2 T_platform_sensor(0.219, -0.03, 0.2);
  const Eigen::Vector2d landmark(3.5, -1.2);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.3, 0.4, 0.1), Eigen::Vector3d(-1.0, 2.0, 3.1),
                                   Eigen::Vector3d(2.0, -2.0, -2.0)}) {
    Eigen::Matrix<double, 2, 3> H;
    predictRangeBearing(Pose2(x.x(), x.y(), x.z()), T_platform_sensor, landmark, &H);
    const auto h = [&](const Eigen::Vector3d& v) {
      const Eigen::Vector2d z =
          predictRangeBearing(Pose2(v.x(), v.y(), v.z()), T_platform_sensor, landmark);
      // Unwrap around the base point so the difference does not jump at +-pi.
      const Eigen::Vector2d z0 =
          predictRangeBearing(Pose2(x.x(), x.y(), x.z()), T_platform_sensor, landmark);
      return Eigen::Vector2d(z.x(), z0.y() + angleDifference(z.y(), z0.y()));
    };
    EXPECT_TRUE(testing::matricesNear(H, testing::numericalJacobian<2, 3>(h, x), 1e-7));
  }
}

TEST(RangeBearing, ResidualWrapsTheBearing) {
  Measurement m;
  m.kind = MeasurementKind::kRangeBearing;
  m.z = Eigen::Vector2d(2.0, kPi - 0.01);
  const Eigen::Vector2d nu = measurementResidual(m, Eigen::Vector2d(1.9, -kPi + 0.01));
  EXPECT_NEAR(nu.x(), 0.1, 1e-12);
  EXPECT_NEAR(nu.y(), -0.02, 1e-12);
}

TEST(RangeBearing, ValidationNamesTheField) {
  RangeBearingSensor s;
  s.range_std_m = 0.0;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = RangeBearingSensor{};
  s.gate_probability = 1.0;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = RangeBearingSensor{};
  s.huber_k = std::numeric_limits<double>::infinity();  // off is allowed
  EXPECT_NO_THROW(validate(s));
}

}  // namespace omniloc
