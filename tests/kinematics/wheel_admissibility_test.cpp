#include "omniloc/kinematics/wheel_admissibility.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

namespace omniloc {

namespace {

/// Every wheel rolling along its contact velocity under the twist (vx, vy, omega): admissible.
ModuleDirections directionsFor(const Platform& platform, double vx, double vy, double omega) {
  ModuleDirections d{};
  for (int i = 0; i < platform.moduleCount(); ++i) {
    const Eigen::Vector2d& p = platform.modules[i].p_contact_in_platform;
    const double phi = std::atan2(vy + omega * p.x(), vx - omega * p.y());
    d[i] = {std::cos(phi), std::sin(phi)};
  }
  return d;
}

void turn(ModuleDirections& d, int i, double angle_rad) {
  const double phi = std::atan2(d[i].sin, d[i].cos) + angle_rad;
  d[i] = {std::cos(phi), std::sin(phi)};
}

/// The definition, with a full eigen solver: sqrt(lambda_min(N^T N) / n).
double referenceMisalignment(const Platform& platform, const ModuleDirections& d) {
  const int n = platform.moduleCount();
  double length2 = 0.0;
  for (const WheelModule& m : platform.modules) {
    length2 += m.p_contact_in_platform.squaredNorm() / n;
  }
  Eigen::MatrixXd N(n, 3);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = platform.modules[i].p_contact_in_platform;
    N.row(i) << -d[i].sin, d[i].cos, (p.x() * d[i].cos + p.y() * d[i].sin) / std::sqrt(length2);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(N.transpose() * N);
  return std::sqrt(std::max(0.0, solver.eigenvalues()(0)) / n);
}

}  // namespace

TEST(WheelAdmissibility, RigidMotionsAreAdmissible) {
  const Platform platform = thesisPlatform();
  for (const auto& [vx, vy, omega] :
       {std::array{1.0, 0.0, 0.0}, std::array{0.3, -0.7, 0.0}, std::array{0.0, 0.0, 1.0},
        std::array{0.3, 0.0, 0.17}, std::array{-0.2, 0.4, -2.0}}) {
    EXPECT_LT(WheelAdmissibility(platform).misalignmentRad(directionsFor(platform, vx, vy, omega)),
              1e-7)
        << vx << " " << vy << " " << omega;
  }
}

TEST(WheelAdmissibility, MeasuresTheAngleNoRigidMotionAbsorbs) {
  const Platform platform = thesisPlatform();
  for (const double delta : {1e-4, 1e-3, 1e-2}) {
    ModuleDirections d = directionsFor(platform, 0.3, 0.0, 0.17);
    turn(d, 2, delta);
    const double measured = WheelAdmissibility(platform).misalignmentRad(d);
    const double reference = referenceMisalignment(platform, d);
    // Never above the definition, and equal to first order in the small angle.
    EXPECT_LE(measured, reference * (1.0 + 1e-9));
    EXPECT_NEAR(measured, reference, 0.02 * reference) << delta;
    // One of four wheels turned by delta: the other three absorb part of it, never all.
    EXPECT_GT(measured, 0.1 * delta);
    EXPECT_LT(measured, 0.5 * delta);
  }
}

TEST(WheelAdmissibility, FightingWheelsOnAStraightLine) {
  // All wheels parallel but one toed in: the classic misaligned axle.
  const Platform platform = thesisPlatform();
  ModuleDirections d = directionsFor(platform, 1.0, 0.0, 0.0);
  EXPECT_LT(WheelAdmissibility(platform).misalignmentRad(d), 1e-12);
  turn(d, 0, 0.01);
  turn(d, 1, -0.01);
  EXPECT_NEAR(WheelAdmissibility(platform).misalignmentRad(d), referenceMisalignment(platform, d),
              1e-4);
  EXPECT_GT(WheelAdmissibility(platform).misalignmentRad(d), 1e-3);
}

TEST(WheelAdmissibility, TwoWheelsCannotFight) {
  const Platform platform = differentialDrivePlatform(0.2, 0.05);
  ModuleDirections d = directionsFor(platform, 1.0, 0.0, 0.0);
  turn(d, 0, 0.3);
  EXPECT_EQ(WheelAdmissibility(platform).misalignmentRad(d), 0.0);
}

}  // namespace omniloc
