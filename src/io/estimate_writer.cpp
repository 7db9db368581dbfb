#include "omniloc/io/estimate_writer.hpp"

#include <cmath>

namespace omniloc::io {

EstimateWriter::EstimateWriter(const std::string& path, EstimateFormat format)
    : out_(path), format_(format) {
  out_.text(format == EstimateFormat::kTum
                ? "# t tx ty tz qx qy qz qw\n"
                : "t,x,y,psi,cov_xx,cov_xy,cov_xpsi,cov_yy,cov_ypsi,cov_psipsi\n");
}

void EstimateWriter::write(const EstimateRow& r) {
  const Pose2& T = r.T_world_platform;
  if (format_ == EstimateFormat::kTum) {
    // z = 0, yaw about z: the quaternion (0, 0, sin(psi/2), cos(psi/2)).
    const double half = 0.5 * T.heading();
    out_.row({r.t_s, T.x(), T.y(), 0.0, 0.0, 0.0, std::sin(half), std::cos(half)}, ' ');
  } else {
    const Eigen::Matrix3d& P = r.covariance;
    out_.row(
        {r.t_s, T.x(), T.y(), T.heading(), P(0, 0), P(0, 1), P(0, 2), P(1, 1), P(1, 2), P(2, 2)});
  }
  ++rows_;
}

}  // namespace omniloc::io
