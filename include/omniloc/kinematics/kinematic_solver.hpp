#pragma once
// Redundancy resolution: platform increment from the wheel chords (thesis Chapter 2).

#include <Eigen/Core>
#include <string_view>

#include "omniloc/geometry/increment2.hpp"
#include "omniloc/kinematics/wheel_displacement.hpp"

namespace omniloc {

enum class KinematicsMethod {
  kLeastSquares,  ///< eq. (2.3): pseudo-inverse of M, any N >= 2
  kAveraging,     ///< eq. (2.5): the thesis's "differential drive" mean, four-module rectangle
};

std::string_view toString(KinematicsMethod method);
/// Parses "lsq" or "averaging"; throws std::invalid_argument naming the value otherwise.
KinematicsMethod parseKinematicsMethod(std::string_view text);

/// The 3 x 2N matrix of the stacked wheel-velocity system (2.2), rows [1 0 -Py_i], [0 1 Px_i].
using WheelMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 2 * kMaxModules, 3>;
/// A 3 x 2N linear solution, increment = G * d, zero-padded to the fixed 3 x 2 kMaxModules.
using SolutionMatrix = Eigen::Matrix<double, 3, 2 * kMaxModules>;

WheelMatrix wheelMatrix(const Platform& platform);

/// Both solutions of the thesis are linear in the stacked chords, so each is a fixed matrix G,
/// built once; per sample the solver is a 3 x 2N product.
class KinematicSolver {
 public:
  /// Throws std::invalid_argument when the method does not fit the platform (averaging needs
  /// the four-module rectangle).
  KinematicSolver(const Platform& platform, KinematicsMethod method);

  KinematicsMethod method() const { return method_; }
  const SolutionMatrix& solutionMatrix() const { return G_; }

  Increment2 solve(const StackedDisplacement& d) const {
    return Increment2::fromVector(G_ * d);
  }

 private:
  KinematicsMethod method_;
  SolutionMatrix G_;
};

}  // namespace omniloc
