#include "omniloc/kinematics/wheel_admissibility.hpp"

#include <Eigen/LU>  // determinant
#include <algorithm>
#include <cmath>

namespace omniloc {

namespace {

double rmsContactDistance(const Platform& platform) {
  double sum = 0.0;
  for (const WheelModule& module : platform.modules) {
    sum += module.p_contact_in_platform.squaredNorm();
  }
  return std::sqrt(sum / platform.moduleCount());
}

}  // namespace

double wheelMisalignmentRad(const Platform& platform, const ModuleDirections& directions) {
  const int n = platform.moduleCount();
  const double length = rmsContactDistance(platform);
  if (n < 3 || !(length > 0.0)) {
    return 0.0;
  }
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = platform.modules[i].p_contact_in_platform;
    const UnitDirection& e = directions[i];
    const Eigen::Vector3d row(-e.sin, e.cos, (p.x() * e.cos + p.y() * e.sin) / length);
    A.selfadjointView<Eigen::Lower>().rankUpdate(row);
  }
  A.triangularView<Eigen::StrictlyUpper>() = A.transpose();
  const double c2 = A(0, 0) * A(1, 1) - A(0, 1) * A(0, 1) + A(0, 0) * A(2, 2) - A(0, 2) * A(0, 2) +
                    A(1, 1) * A(2, 2) - A(1, 2) * A(1, 2);
  if (!(c2 > 0.0)) {
    return 0.0;
  }
  const double lambda_min = std::max(0.0, A.determinant() / c2);
  return std::sqrt(lambda_min / n);
}

}  // namespace omniloc
