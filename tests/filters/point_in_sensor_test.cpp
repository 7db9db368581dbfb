// The stereo camera's measurement model in the fusion core: a mapped landmark's position in the
// camera frame.

#include <gtest/gtest.h>

#include "omniloc/filters/measurement_model.hpp"
#include "omniloc/geometry/angle.hpp"
#include "support/numerical_jacobian.hpp"

namespace omniloc {

TEST(PointInSensor, HandWorkedGeometry) {
  // Platform at (1, 1) facing +y; camera 0.5 m ahead, turned 90 deg left (facing -x), so it sits
  // at (1, 1.5). A landmark at (-2, 1.5) is 3 m straight ahead of it; one at (1, -0.5) is 2 m
  // to its left (+y in the camera frame).
  const Pose2 T_world_platform(1.0, 1.0, kPi / 2);
  const Pose2 T_platform_camera(0.5, 0.0, kPi / 2);
  const Eigen::Vector2d ahead =
      predictPointInSensor(T_world_platform, T_platform_camera, Eigen::Vector2d(-2.0, 1.5));
  EXPECT_NEAR(ahead.x(), 3.0, 1e-12);
  EXPECT_NEAR(ahead.y(), 0.0, 1e-12);
  const Eigen::Vector2d left =
      predictPointInSensor(T_world_platform, T_platform_camera, Eigen::Vector2d(1.0, -0.5));
  EXPECT_NEAR(left.x(), 0.0, 1e-12);
  EXPECT_NEAR(left.y(), 2.0, 1e-12);
}

TEST(PointInSensor, JacobianMatchesNumerical) {
  const Pose2 T_platform_camera(0.3, -0.04, 0.15);
  const Eigen::Vector2d landmark(5.0, 3.5);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(2.0, 2.0, 0.78), Eigen::Vector3d(-1.0, 2.0, 3.1),
                                   Eigen::Vector3d(2.0, -2.0, -2.0)}) {
    Eigen::Matrix<double, 2, 3> H;
    predictPointInSensor(Pose2(x.x(), x.y(), x.z()), T_platform_camera, landmark, &H);
    const auto h = [&](const Eigen::Vector3d& v) {
      return predictPointInSensor(Pose2(v.x(), v.y(), v.z()), T_platform_camera, landmark);
    };
    EXPECT_TRUE(testing::matricesNear(H, testing::numericalJacobian<2, 3>(h, x), 1e-7));
  }
}

TEST(PointInSensor, MeasurementDispatchesToIt) {
  Measurement m;
  m.kind = MeasurementKind::kPointInSensor;
  m.T_platform_sensor = Pose2(0.3, 0.0, 0.0);
  m.p_target_world = Eigen::Vector2d(5.0, 2.0);
  Eigen::Matrix<double, 2, 3> H_model;
  Eigen::Matrix<double, 2, 3> H_direct;
  const Pose2 T(2.0, 2.0, 0.0);
  const Eigen::Vector2d h = predictMeasurement(m, T, &H_model);
  EXPECT_TRUE(h.isApprox(predictPointInSensor(T, m.T_platform_sensor, m.p_target_world, &H_direct)));
  EXPECT_TRUE(H_model.isApprox(H_direct));
  EXPECT_NEAR(h.x(), 2.7, 1e-12);
  // No wrapping of either component: a point is not an angle.
  m.z = Eigen::Vector2d(2.7, 7.0);
  EXPECT_NEAR(measurementResidual(m, h).y(), 7.0, 1e-12);
}

}  // namespace omniloc
