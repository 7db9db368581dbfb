#include "omniloc/kinematics/kinematic_solver.hpp"

#include <gtest/gtest.h>

#include "support/odometry_fixtures.hpp"

namespace omniloc {

namespace {

Increment2 solveFor(const Platform& platform, KinematicsMethod method, const Increment2& inc) {
  const auto pair = testing::samplesForIncrement(platform, inc);
  WheelDisplacements wheels;
  computeWheelDisplacements(platform, pair.previous, pair.current, wheels);
  return KinematicSolver(platform, method).solve(wheels.d);
}

void expectIncrementNear(const Increment2& a, const Increment2& b, double tol) {
  EXPECT_NEAR(a.dx_m, b.dx_m, tol);
  EXPECT_NEAR(a.dy_m, b.dy_m, tol);
  EXPECT_NEAR(a.dpsi_rad, b.dpsi_rad, tol);
}

}  // namespace

TEST(KinematicSolver, BothSolutionsRecoverRigidMotionOnTheRectangle) {
  for (const Increment2& inc : {Increment2{0.01, 0.0, 0.0}, Increment2{0.004, -0.003, 0.002},
                                Increment2{0.0, 0.0, -0.01}, Increment2{-0.002, 0.001, 0.003}}) {
    expectIncrementNear(solveFor(thesisPlatform(), KinematicsMethod::kLeastSquares, inc), inc,
                        1e-15);
    expectIncrementNear(solveFor(thesisPlatform(), KinematicsMethod::kAveraging, inc), inc, 1e-15);
  }
}

TEST(KinematicSolver, LeastSquaresWorksForAnyLayout) {
  Platform three;
  three.name = "tricycle";
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.4, 0.0), Eigen::Vector2d(-0.1, 0.3),
                                   Eigen::Vector2d(-0.2, -0.25)}) {
    WheelModule m;
    m.name = "M";
    m.p_contact_in_platform = p;
    three.modules.push_back(m);
  }
  const Increment2 inc{0.003, 0.002, -0.004};
  expectIncrementNear(solveFor(three, KinematicsMethod::kLeastSquares, inc), inc, 1e-15);
  EXPECT_THROW(KinematicSolver(three, KinematicsMethod::kAveraging), std::invalid_argument);
}

TEST(KinematicSolver, DifferentialDriveMatchesEquation24) {
  const Platform diff = differentialDrivePlatform(0.2, 0.05);
  // Fixed wheels: only forward motion and rotation are realisable.
  const Increment2 inc{0.01, 0.0, 0.02};
  expectIncrementNear(solveFor(diff, KinematicsMethod::kLeastSquares, inc), inc, 1e-15);
  StackedDisplacement d = StackedDisplacement::Zero();
  d.head<4>() << 0.012, 0.0, 0.008, 0.0;  // right, left
  const Increment2 out = KinematicSolver(diff, KinematicsMethod::kLeastSquares).solve(d);
  EXPECT_NEAR(out.dx_m, 0.010, 1e-15);                  // (vr + vl) / 2
  EXPECT_NEAR(out.dpsi_rad, (0.012 - 0.008) / 0.4, 1e-15);  // right wheel faster: turns left
  EXPECT_NEAR(out.dy_m, 0.0, 1e-15);
}

TEST(KinematicSolver, SolutionsDifferOnlyInHeadingAndAgreeOnASquare) {
  // Inconsistent chords (fighting wheels): LSQ and averaging share dPx, dPy (both are means on
  // the rectangle) and differ in dpsi unless l == w.
  StackedDisplacement d = StackedDisplacement::Zero();
  d.head<8>() << 0.010, 0.001, 0.011, 0.002, 0.009, -0.001, 0.010, -0.003;
  const Increment2 lsq = KinematicSolver(thesisPlatform(), KinematicsMethod::kLeastSquares).solve(d);
  const Increment2 avg = KinematicSolver(thesisPlatform(), KinematicsMethod::kAveraging).solve(d);
  EXPECT_NEAR(lsq.dx_m, avg.dx_m, 1e-15);
  EXPECT_NEAR(lsq.dy_m, avg.dy_m, 1e-15);
  EXPECT_GT(std::abs(lsq.dpsi_rad - avg.dpsi_rad), 1e-5);
  const Platform square = rectanglePlatform(0.25, 0.25, 0.05);
  EXPECT_NEAR(KinematicSolver(square, KinematicsMethod::kLeastSquares).solve(d).dpsi_rad,
              KinematicSolver(square, KinematicsMethod::kAveraging).solve(d).dpsi_rad, 1e-15);
}

TEST(WheelDisplacement, ArcFactorShortensTheChordOfASteeringWheel) {
  Platform p = thesisPlatform();
  OdometrySample a;
  OdometrySample b;
  a.module_count = b.module_count = 4;
  b.t_s = 0.008;
  const double dphi = 0.4;
  b.steer_rad[0] = dphi;
  b.drive_rad[0] = 1.0 / p.modules[0].wheel_radius_m;  // rolled 1 m along the arc
  WheelDisplacements w;
  computeWheelDisplacements(p, a, b, w);
  // Chord of a unit arc turning by dphi: 2 sin(dphi/2)/dphi long, along dphi/2.
  EXPECT_NEAR(w.d.segment<2>(0).norm(), std::sin(dphi / 2) / (dphi / 2), 1e-15);
  EXPECT_NEAR(std::atan2(w.d(1), w.d(0)), dphi / 2, 1e-15);
  EXPECT_NEAR(w.rolled_m[0], 1.0, 1e-15);
}

TEST(WheelDisplacement, SteeringThroughPiIsWrapped) {
  Platform p = thesisPlatform();
  OdometrySample a;
  OdometrySample b;
  a.module_count = b.module_count = 4;
  a.steer_rad[1] = kPi - 0.05;
  b.steer_rad[1] = -kPi + 0.05;  // turned by +0.1 through pi
  b.drive_rad[1] = 0.1 / p.modules[1].wheel_radius_m;
  WheelDisplacements w;
  computeWheelDisplacements(p, a, b, w);
  EXPECT_NEAR(w.d.segment<2>(2).norm(), 0.1 * std::sin(0.05) / 0.05, 1e-15);
  EXPECT_NEAR(w.d(2), -w.d.segment<2>(2).norm(), 1e-12);  // chord points along -x
}

}  // namespace omniloc
