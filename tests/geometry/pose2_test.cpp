#include "omniloc/geometry/pose2.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "omniloc/geometry/increment2.hpp"

namespace omniloc {

namespace {
void expectPoseNear(const Pose2& a, const Pose2& b, double tol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(angleDifference(a.heading(), b.heading()), 0.0, tol);
}
}  // namespace

TEST(Pose2, ComposeMapsPointsThroughBothFrames) {
  const Pose2 T_world_platform(1.0, 2.0, kPi / 2.0);
  const Pose2 T_platform_camera(0.3, 0.0, 0.0);
  const Pose2 T_world_camera = T_world_platform * T_platform_camera;
  expectPoseNear(T_world_camera, Pose2(1.0, 2.3, kPi / 2.0), 1e-12);
  const Eigen::Vector2d p_in_camera(1.0, 0.0);
  EXPECT_TRUE((T_world_camera * p_in_camera)
                  .isApprox(T_world_platform * (T_platform_camera * p_in_camera)));
}

TEST(Pose2, InverseAndBetween) {
  const Pose2 a(1.0, -2.0, 2.5);
  const Pose2 b(-0.5, 4.0, -2.9);
  expectPoseNear(a * a.inverse(), Pose2(), 1e-12);
  expectPoseNear(a * a.between(b), b, 1e-12);
}

TEST(Rotation2, TurnedByMatchesTheRotationOfTheSum) {
  // Small turns (the series) and large ones (library calls), across the wrap at pi.
  for (const double start : {0.3, -2.0, 3.1, -3.14}) {
    for (const double delta : {0.0, 1e-9, -2e-3, 0.029, 0.031, -0.5, 2.0}) {
      const Rotation2 turned = Rotation2(start).turnedBy(delta);
      const Rotation2 direct(start + delta);
      EXPECT_NEAR(angleDifference(turned.angle(), direct.angle()), 0.0, 1e-15);
      EXPECT_NEAR(turned.cos(), direct.cos(), 1e-15);
      EXPECT_NEAR(turned.sin(), direct.sin(), 1e-15);
    }
  }
  // A long chain of small turns stays on the unit circle and on its angle: the angle and the
  // (cos, sin) pair each take a few roundings per turn, so they may part by at most about
  // n * 4 eps after n turns (rounding that does not cancel), never by more.
  constexpr int kTurns = 100000;
  Rotation2 chained(0.7);
  for (int k = 0; k < kTurns; ++k) {
    chained = chained.turnedBy(k % 2 == 0 ? 1e-3 : -0.7e-3);
  }
  const Rotation2 direct(chained.angle());
  const double bound = kTurns * 4.0 * std::numeric_limits<double>::epsilon();
  EXPECT_NEAR(chained.cos(), direct.cos(), bound);
  EXPECT_NEAR(chained.sin(), direct.sin(), bound);
  EXPECT_NEAR(std::hypot(chained.cos(), chained.sin()), 1.0, 1e-15);
}

TEST(Increment2, QuarterCircleEndsWhereGeometrySays) {
  // Radius 2 m, a quarter turn CCW: arc length pi, ends at (2, 2) facing +y.
  const Pose2 end = exp({kPi, 0.0, kPi / 2.0});
  expectPoseNear(end, Pose2(2.0, 2.0, kPi / 2.0), 1e-12);
}

TEST(Increment2, ExpLogRoundTrip) {
  for (const Increment2& inc : {Increment2{0.3, -0.1, 0.7}, Increment2{0.0, 0.0, 0.0},
                                Increment2{1.0, 0.5, 1e-9}, Increment2{0.0, 0.0, -3.0}}) {
    const Increment2 back = log(exp(inc));
    EXPECT_NEAR(back.dx_m, inc.dx_m, 1e-12);
    EXPECT_NEAR(back.dy_m, inc.dy_m, 1e-12);
    EXPECT_NEAR(back.dpsi_rad, inc.dpsi_rad, 1e-12);
  }
}

TEST(Increment2, PureRotationDoesNotTranslate) {
  expectPoseNear(exp({0.0, 0.0, 2.0}), Pose2(0.0, 0.0, 2.0), 1e-15);
}

}  // namespace omniloc
