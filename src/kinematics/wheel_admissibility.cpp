#include "omniloc/kinematics/wheel_admissibility.hpp"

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
  // A = N^T N by its six distinct entries (a call into Eigen's rank update cost more than the
  // whole accumulation).
  double a00 = 0.0, a01 = 0.0, a02 = 0.0, a11 = 0.0, a12 = 0.0, a22 = 0.0;
  for (int i = 0; i < module_count_; ++i) {
    const Eigen::Vector2d& p = p_over_length_[i];
    const UnitDirection& e = directions[i];
    const double r0 = -e.sin;
    const double r1 = e.cos;
    const double r2 = p.x() * e.cos + p.y() * e.sin;
    a00 += r0 * r0;
    a01 += r0 * r1;
    a02 += r0 * r2;
    a11 += r1 * r1;
    a12 += r1 * r2;
    a22 += r2 * r2;
  }
  const double c2 = a00 * a11 - a01 * a01 + a00 * a22 - a02 * a02 + a11 * a22 - a12 * a12;
  if (!(c2 > 0.0)) {
    return 0.0;
  }
  const double det =
      a00 * (a11 * a22 - a12 * a12) - a01 * (a01 * a22 - a12 * a02) + a02 * (a01 * a12 - a11 * a02);
  const double lambda_min = std::max(0.0, det / c2);
  return std::sqrt(lambda_min / module_count_);
}

}  // namespace omniloc
