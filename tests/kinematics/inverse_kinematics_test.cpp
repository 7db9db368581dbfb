#include "omniloc/kinematics/inverse_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

TEST(InverseKinematics, ForwardThenInverseIsIdentity) {
  const Platform p = thesisPlatform();
  const Twist2 twist{0.3, -0.1, 0.4};
  for (const WheelModule& m : p.modules) {
    const ModuleCommand cmd = moduleCommand(m, twist, 0.0);
    const Eigen::Vector2d v = contactVelocity(twist, m.p_contact_in_platform);
    EXPECT_NEAR(cmd.speed_mps * std::cos(cmd.angle_rad), v.x(), 1e-15);
    EXPECT_NEAR(cmd.speed_mps * std::sin(cmd.angle_rad), v.y(), 1e-15);
  }
}

TEST(InverseKinematics, ReversesTheWheelRatherThanTurningItAround) {
  const WheelModule m = thesisPlatform().modules[0];
  const ModuleCommand backwards = moduleCommand(m, {-0.2, 0.0, 0.0}, 0.0);
  EXPECT_NEAR(backwards.angle_rad, 0.0, 1e-15);
  EXPECT_NEAR(backwards.speed_mps, -0.2, 1e-15);
}

TEST(InverseKinematics, HoldsTheAngleAtStandstill) {
  const WheelModule m = thesisPlatform().modules[0];
  const ModuleCommand still = moduleCommand(m, {}, 0.7);
  EXPECT_DOUBLE_EQ(still.angle_rad, 0.7);
  EXPECT_DOUBLE_EQ(still.speed_mps, 0.0);
}

TEST(InverseKinematics, FixedWheelProjectsTheVelocity) {
  const WheelModule left = differentialDrivePlatform(0.2, 0.05).modules[1];
  const ModuleCommand cmd = moduleCommand(left, {0.3, 0.0, 0.5}, 0.0);
  EXPECT_DOUBLE_EQ(cmd.angle_rad, 0.0);
  EXPECT_NEAR(cmd.speed_mps, 0.3 - 0.5 * 0.2, 1e-15);
}

}  // namespace omniloc
