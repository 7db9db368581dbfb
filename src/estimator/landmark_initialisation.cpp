#include "omniloc/estimator/landmark_initialisation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

#include "omniloc/filters/chi_square.hpp"
#include "omniloc/geometry/angle.hpp"

namespace omniloc {

namespace {

/// The point the sighting relates to the world, in the frame of the platform now: the landmark
/// as its range and bearing place it, or for a position fix the sensor itself (its lever arm).
Eigen::Vector2d seenInNowFrame(const InitialSighting& s) {
  const Measurement& m = s.measurement;
  if (m.kind == MeasurementKind::kPositionFix) {
    return s.T_now_then * m.T_platform_sensor.translation();
  }
  const Eigen::Vector2d p_sensor(m.z.x() * std::cos(m.z.y()), m.z.x() * std::sin(m.z.y()));
  return s.T_now_then * (m.T_platform_sensor * p_sensor);
}

/// That point in the world: the landmark's surveyed position, or the fix.
const Eigen::Vector2d& inWorld(const InitialSighting& s) {
  const Measurement& m = s.measurement;
  return m.kind == MeasurementKind::kPositionFix ? m.z : m.p_target_world;
}

std::optional<Pose2> closedFormStart(const InitialSighting* s, std::size_t n) {
  // The two sightings whose points lie farthest apart fix the heading best.
  std::size_t a = 0;
  std::size_t b = 0;
  double widest = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d = (inWorld(s[i]) - inWorld(s[j])).squaredNorm();
      if (d > widest) {
        widest = d;
        a = i;
        b = j;
      }
    }
  }
  if (widest < 1e-6) {
    return std::nullopt;  // one landmark only (or fixes at one spot): the heading is free
  }
  const Eigen::Vector2d world = inWorld(s[b]) - inWorld(s[a]);
  const Eigen::Vector2d seen = seenInNowFrame(s[b]) - seenInNowFrame(s[a]);
  const Rotation2 R(std::atan2(world.y(), world.x()) - std::atan2(seen.y(), seen.x()));
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    p += inWorld(s[i]) - R * seenInNowFrame(s[i]);
  }
  return Pose2(p / static_cast<double>(n), R);
}

}  // namespace

std::optional<InitialPose> poseFromSightings(const InitialSighting* s, std::size_t n,
                                             double probability) {
  if (n < 2) {
    return std::nullopt;
  }
  std::optional<Pose2> start = closedFormStart(s, n);
  if (!start) {
    return std::nullopt;
  }
  Pose2 X = *start;
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  double chi_square = 0.0;
  constexpr int kIterations = 20;
  bool converged = false;
  for (int iteration = 0; iteration < kIterations; ++iteration) {
    information.setZero();
    Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
    chi_square = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Measurement& m = s[i].measurement;
      const Pose2 then = X * s[i].T_now_then;
      Eigen::Matrix<double, 2, 3> H_then;
      const Eigen::Vector2d nu = measurementResidual(m, predictMeasurement(m, then, &H_then));
      // then = X T: p = p_X + R_X t, psi = psi_X + psi_T, so d(then)/dX is I but for the
      // heading column (-(R_X t)_y, (R_X t)_x, 1).
      const Eigen::Vector2d Rt = X.rotation() * s[i].T_now_then.translation();
      Eigen::Matrix3d J_then_X = Eigen::Matrix3d::Identity();
      J_then_X(0, 2) = -Rt.y();
      J_then_X(1, 2) = Rt.x();
      const Eigen::Matrix<double, 2, 3> J = H_then * J_then_X;
      // The dead reckoning's error between then and now, turned into the world frame.
      Eigen::Matrix3d to_world = Eigen::Matrix3d::Identity();
      to_world.topLeftCorner<2, 2>() = X.rotation().matrix();
      const Eigen::Matrix3d relative = to_world * s[i].relative_covariance * to_world.transpose();
      const Eigen::Matrix2d W = (m.R + H_then * relative * H_then.transpose()).inverse();
      information.noalias() += J.transpose() * W * J;
      gradient.noalias() += J.transpose() * W * nu;
      chi_square += nu.dot(W * nu);
    }
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(information);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 1e-12).all()) {
      return std::nullopt;
    }
    const Eigen::Vector3d delta = ldlt.solve(gradient);
    X = Pose2(X.translation() + delta.head<2>(), X.rotation().turnedBy(delta(2)));
    if (delta.head<2>().norm() < 1e-9 && std::abs(delta(2)) < 1e-10) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    return std::nullopt;
  }
  const int dof = static_cast<int>(2 * n) - 3;
  if (dof > 0 && chi_square > chiSquareQuantile(dof, probability)) {
    return std::nullopt;
  }
  InitialPose out;
  out.T_world_platform = X;
  const Eigen::Matrix3d covariance = information.ldlt().solve(Eigen::Matrix3d::Identity());
  out.covariance = 0.5 * (covariance + covariance.transpose());
  out.chi_square = chi_square;
  out.dof = dof;
  if (!out.covariance.allFinite()) {
    return std::nullopt;
  }
  return out;
}

}  // namespace omniloc
