#include "omniloc/geometry/point_registration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

namespace omniloc {

namespace {

constexpr double kMinSpreadM = 1e-9;

[[noreturn]] void fail(const std::string& why) {
  throw std::invalid_argument("point registration: " + why);
}

bool finite(const PointPair& pair) {
  return pair.p_a.allFinite() && pair.p_b.allFinite() && pair.C_a.allFinite() &&
         pair.C_b.allFinite();
}

/// The largest distance of a point of one frame from that frame's mean [m].
double spread(const std::vector<PointPair>& pairs, bool frame_a, const Eigen::Vector2d& mean) {
  double largest = 0.0;
  for (const PointPair& pair : pairs) {
    largest = std::max(largest, ((frame_a ? pair.p_a : pair.p_b) - mean).norm());
  }
  return largest;
}

struct Means {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
};

Means means(const std::vector<PointPair>& pairs) {
  Means m;
  for (const PointPair& pair : pairs) {
    m.a += pair.p_a;
    m.b += pair.p_b;
  }
  const double n = static_cast<double>(pairs.size());
  m.a /= n;
  m.b /= n;
  return m;
}

/// The weight of a frame-b residual, (R^T C_a R + C_b)^-1, by a Cholesky factor so that a
/// covariance that is not positive definite is refused instead of inverted.
Eigen::Matrix2d weightInFrameB(const Rotation2& R_a_b, const PointPair& pair, std::size_t index) {
  const Eigen::Matrix2d R = R_a_b.matrix();
  Eigen::Matrix2d C = R.transpose() * pair.C_a * R + pair.C_b;
  C = 0.5 * (C + C.transpose()).eval();
  const Eigen::LLT<Eigen::Matrix2d> llt(C);
  if (llt.info() != Eigen::Success) {
    fail("pair " + std::to_string(index) +
         ": C_a + R C_b R^T is not positive definite (give each point a covariance)");
  }
  return llt.solve(Eigen::Matrix2d::Identity());
}

struct NormalEquations {
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();  ///< J^T M J
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();     ///< J^T M r
  double cost = 0.0;
};

NormalEquations normalEquations(const std::vector<PointPair>& pairs, const Pose2& T_a_b) {
  NormalEquations n;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    Eigen::Matrix<double, 2, 3> J;
    const Eigen::Vector2d r = registrationResidual(T_a_b, pairs[i], &J);
    const Eigen::Matrix2d M = weightInFrameB(T_a_b.rotation(), pairs[i], i);
    n.information += J.transpose() * M * J;
    n.gradient += J.transpose() * M * r;
    n.cost += r.dot(M * r);
  }
  return n;
}

}  // namespace

void requireRegistrable(const std::vector<PointPair>& pairs) {
  if (pairs.size() < 2) {
    fail("needs at least 2 point pairs to fix a planar pose, got " + std::to_string(pairs.size()));
  }
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (!finite(pairs[i])) {
      fail("pair " + std::to_string(i) + " has a non-finite point or covariance");
    }
  }
  const Means m = means(pairs);
  if (spread(pairs, true, m.a) <= kMinSpreadM) {
    fail("the points of frame a coincide: the rotation is not determined");
  }
  if (spread(pairs, false, m.b) <= kMinSpreadM) {
    fail("the points of frame b coincide: the rotation is not determined");
  }
}

Eigen::Vector2d registrationResidual(const Pose2& T_a_b, const PointPair& pair,
                                     Eigen::Matrix<double, 2, 3>* J_r_pose) {
  const Eigen::Matrix2d R_t = T_a_b.rotation().matrix().transpose();
  const Eigen::Vector2d p_a_from_t = pair.p_a - T_a_b.translation();
  const Eigen::Vector2d rotated = R_t * p_a_from_t;  // = r + p_b
  if (J_r_pose != nullptr) {
    // d R^T / d psi = -S R^T with S the generator [0 -1; 1 0]: -S v = (v_y, -v_x).
    J_r_pose->leftCols<2>() = -R_t;
    J_r_pose->col(2) = Eigen::Vector2d(rotated.y(), -rotated.x());
  }
  return rotated - pair.p_b;
}

Pose2 procrustes(const std::vector<PointPair>& pairs) {
  requireRegistrable(pairs);
  const Means m = means(pairs);
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();  // A*^T B*
  for (const PointPair& pair : pairs) {
    S += (pair.p_b - m.b) * (pair.p_a - m.a).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix2d U = svd.matrixU();
  const Eigen::Matrix2d V = svd.matrixV();
  // The reflection fix: flip the weakest direction when V U^T is a reflection.
  const Eigen::Vector2d d(1.0, (V * U.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
  const Eigen::Matrix2d R = V * d.asDiagonal() * U.transpose();
  const Rotation2 R_a_b(std::atan2(R(1, 0), R(0, 0)));
  return {m.a - R_a_b * m.b, R_a_b};
}

Registration registerPoints(const std::vector<PointPair>& pairs,
                            const RegistrationOptions& options) {
  Registration out;
  out.T_a_b = procrustes(pairs);
  out.dof = 2 * static_cast<int>(pairs.size()) - 3;
  NormalEquations n = normalEquations(pairs, out.T_a_b);
  while (out.iterations < options.max_iterations) {
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(n.information);
    const Eigen::Vector3d step = -ldlt.solve(n.gradient);
    if (ldlt.info() != Eigen::Success || !step.allFinite()) {
      fail("the information matrix J^T W J is singular");
    }
    out.T_a_b =
        Pose2(out.T_a_b.translation() + step.head<2>(), out.T_a_b.rotation().turnedBy(step(2)));
    ++out.iterations;
    n = normalEquations(pairs, out.T_a_b);
    if (step.head<2>().norm() <= options.step_tolerance_m &&
        std::abs(step(2)) <= options.step_tolerance_rad) {
      out.converged = true;
      break;
    }
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(n.information);
  out.covariance = ldlt.solve(Eigen::Matrix3d::Identity());
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose()).eval();
  out.cost = n.cost;
  return out;
}

}  // namespace omniloc
