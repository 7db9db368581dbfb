#include "omniloc/kinematics/wheel_admissibility.hpp"

#include <Eigen/LU>  // determinant
#include <algorithm>
#include <cmath>

namespace omniloc {

WheelAdmissibility::WheelAdmissibility(const Platform& platform) {
  const int n = platform.moduleCount();
  double sum = 0.0;
  for (const WheelModule& module : platform.modules) {
    sum += module.p_contact_in_platform.squaredNorm();
  }
  const double length = n > 0 ? std::sqrt(sum / n) : 0.0;  // RMS contact distance L
  if (n < 3 || !(length > 0.0)) {
    return;  // module_count_ stays 0: always admissible
  }
  module_count_ = n;
  for (int i = 0; i < n; ++i) {
    p_over_length_[i] = platform.modules[i].p_contact_in_platform / length;
  }
}

double WheelAdmissibility::misalignmentRad(const ModuleDirections& directions) const {
  if (module_count_ < 3) {
    return 0.0;
  }
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  for (int i = 0; i < module_count_; ++i) {
    const Eigen::Vector2d& p = p_over_length_[i];
    const UnitDirection& e = directions[i];
    const Eigen::Vector3d row(-e.sin, e.cos, p.x() * e.cos + p.y() * e.sin);
    A.selfadjointView<Eigen::Lower>().rankUpdate(row);
  }
  A.triangularView<Eigen::StrictlyUpper>() = A.transpose();
  const double c2 = A(0, 0) * A(1, 1) - A(0, 1) * A(0, 1) + A(0, 0) * A(2, 2) - A(0, 2) * A(0, 2) +
                    A(1, 1) * A(2, 2) - A(1, 2) * A(1, 2);
  if (!(c2 > 0.0)) {
    return 0.0;
  }
  const double lambda_min = std::max(0.0, A.determinant() / c2);
  return std::sqrt(lambda_min / module_count_);
}

}  // namespace omniloc
