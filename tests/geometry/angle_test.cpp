#include "omniloc/geometry/angle.hpp"

#include <gtest/gtest.h>

namespace omniloc {

TEST(WrapAngle, KeepsValuesInRange) {
  EXPECT_DOUBLE_EQ(wrapAngle(0.3), 0.3);
  EXPECT_DOUBLE_EQ(wrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);  // (-pi, pi]: -pi maps to +pi
}

TEST(WrapAngle, WrapsMultipleTurns) {
  EXPECT_NEAR(wrapAngle(3.0 * kPi + 0.1), -kPi + 0.1, 1e-12);
  EXPECT_NEAR(wrapAngle(-7.0 * kPi / 2.0), kPi / 2.0, 1e-12);
  EXPECT_NEAR(wrapAngle(100.0), 100.0 - 16.0 * 2.0 * kPi, 1e-12);
}

TEST(AngleDifference, TakesTheShortWayThroughPi) {
  EXPECT_NEAR(angleDifference(kPi - 0.1, -kPi + 0.1), -0.2, 1e-12);
  EXPECT_NEAR(angleDifference(-kPi + 0.1, kPi - 0.1), 0.2, 1e-12);
}

}  // namespace omniloc
