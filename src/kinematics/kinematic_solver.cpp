#include "omniloc/kinematics/kinematic_solver.hpp"

#include <Eigen/Dense>
#include <stdexcept>
#include <string>

namespace omniloc {

std::string_view toString(KinematicsMethod method) {
  return method == KinematicsMethod::kLeastSquares ? "lsq" : "averaging";
}

KinematicsMethod parseKinematicsMethod(std::string_view text) {
  if (text == "lsq") {
    return KinematicsMethod::kLeastSquares;
  }
  if (text == "averaging") {
    return KinematicsMethod::kAveraging;
  }
  throw std::invalid_argument("unknown kinematics '" + std::string(text) +
                              "' (expected lsq or averaging)");
}

WheelMatrix wheelMatrix(const Platform& platform) {
  const int n = platform.moduleCount();
  WheelMatrix M(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = platform.modules[i].p_contact_in_platform;
    M.row(2 * i) << 1.0, 0.0, -p.y();
    M.row(2 * i + 1) << 0.0, 1.0, p.x();
  }
  return M;
}

namespace {

SolutionMatrix leastSquaresMatrix(const Platform& platform) {
  const WheelMatrix M = wheelMatrix(platform);
  const Eigen::Matrix3d MtM = M.transpose() * M;
  // Solved, not inverted: G = (M^T M)^-1 M^T.
  SolutionMatrix G = SolutionMatrix::Zero();
  G.leftCols(M.rows()) = MtM.ldlt().solve(M.transpose());
  return G;
}

SolutionMatrix averagingMatrix(const Platform& platform) {
  const auto rectangle = platform.rectangle();
  if (!rectangle) {
    throw std::invalid_argument(
        "the averaging solution (2.5) needs four modules laid out as WM1 (+l,-w), WM2 (+l,+w), "
        "WM3 (-l,+w), WM4 (-l,-w); platform '" +
        platform.name + "' is not; use lsq");
  }
  const double kx = 1.0 / (8.0 * rectangle->half_width_m);   // x-velocity pairs over 2w
  const double ky = 1.0 / (8.0 * rectangle->half_length_m);  // y-velocity pairs over 2l
  SolutionMatrix G = SolutionMatrix::Zero();
  for (int i = 0; i < 4; ++i) {
    G(0, 2 * i) = 0.25;
    G(1, 2 * i + 1) = 0.25;
  }
  // psidot = 1/4 [(v1x - v2x)/2w + (v2y - v3y)/2l + (v4x - v3x)/2w + (v1y - v4y)/2l]
  const double x_signs[4] = {+1.0, -1.0, -1.0, +1.0};
  const double y_signs[4] = {+1.0, +1.0, -1.0, -1.0};
  for (int i = 0; i < 4; ++i) {
    G(2, 2 * i) = x_signs[i] * kx;
    G(2, 2 * i + 1) = y_signs[i] * ky;
  }
  return G;
}

}  // namespace

KinematicSolver::KinematicSolver(const Platform& platform, KinematicsMethod method)
    : method_(method),
      G_(method == KinematicsMethod::kLeastSquares ? leastSquaresMatrix(platform)
                                                   : averagingMatrix(platform)) {}

}  // namespace omniloc
