#include "omniloc/calibration/odometry_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <map>
#include <stdexcept>

namespace omniloc {

OdometryCalibration calibrateOdometry(const std::vector<OdometryRun>& runs, int module_count) {
  std::map<std::string, std::vector<const OdometryRun*>> groups;
  for (const OdometryRun& r : runs) {
    groups[r.series].push_back(&r);
  }
  if (groups.empty()) {
    throw std::invalid_argument("odometry calibration: no runs");
  }
  OdometryCalibration out;
  Eigen::Vector3d m2_total = Eigen::Vector3d::Zero();
  Eigen::Vector3d unit_total = Eigen::Vector3d::Zero();
  for (const auto& [name, members] : groups) {
    if (members.size() < 2) {
      throw std::invalid_argument("odometry calibration: series '" + name +
                                  "' has 1 run; a variance needs at least 2");
    }
    OdometrySeriesResult s;
    s.series = name;
    s.runs = static_cast<int>(members.size());
    s.straight = members.front()->straight;
    std::vector<double> e[3];
    Eigen::Vector3d unit_ind = Eigen::Vector3d::Zero();
    Eigen::Vector3d unit_com = Eigen::Vector3d::Zero();
    for (const OdometryRun* r : members) {
      for (int a = 0; a < 3; ++a) {
        e[a].push_back(r->end_error(a));
      }
      unit_ind += r->P_independent.diagonal() / s.runs;
      unit_com += r->P_common.diagonal() / s.runs;
      s.distance_m += r->distance_m / s.runs;
    }
    s.e_long = errorMoments(e[0]);
    s.e_lat = errorMoments(e[1]);
    s.e_psi = errorMoments(e[2]);
    s.measured_m2 = {s.e_long.m2, s.e_lat.m2, s.e_psi.m2};
    if (!(unit_ind.array() > 0.0).all()) {
      throw std::invalid_argument("odometry calibration: series '" + name +
                                  "' has no motion on some axis (the model predicts no error)");
    }
    s.Vo_axis = s.measured_m2.cwiseQuotient(unit_ind);
    m2_total += s.measured_m2 * s.runs;
    unit_total += unit_ind * s.runs;
    s.model_independent = unit_ind;  // scaled below, once Vo is known
    s.model_correlated = unit_com;   // (temporarily the common-mode unit variances)
    out.series.push_back(s);
  }
  const Eigen::Vector3d Vo_axes = m2_total.cwiseQuotient(unit_total);
  out.Vo_long = Vo_axes(0);
  out.Vo_lat = Vo_axes(1);
  out.Vo_psi = Vo_axes(2);
  out.Vo = out.Vo_lat;
  // The correlated fit: m2 = alpha P_ind + beta P_com per series and axis, alpha = Vo (1 - rho),
  // beta = Vo rho. Each equation weighted by runs / model^2: an m2 of n runs has variance
  // 2 model^2 / n, and weighting by the measured m2 instead would favour the series that came
  // out small by chance and bias the fit low. The model depends on the fit, so iterate from the
  // diagonal model (a few rounds suffice).
  Eigen::Vector2d fit(out.Vo_lat, 0.0);
  for (int round = 0; round < 5; ++round) {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (const OdometrySeriesResult& s : out.series) {
      for (int a = 0; a < 3; ++a) {
        const Eigen::Vector2d x(s.model_independent(a), s.model_correlated(a));  // unit models
        const double model = std::max(fit.dot(x), 1e-12 * s.measured_m2(a));
        const double w = s.runs / (model * model);
        A += w * x * x.transpose();
        b += w * x * s.measured_m2(a);
      }
    }
    fit = A.ldlt().solve(b);
  }
  out.Vo_correlated = fit.x() + fit.y();
  const double rho_min = -1.0 / std::max(1, module_count - 1);
  out.wheel_correlation =
      out.Vo_correlated > 0.0 ? std::clamp(fit.y() / out.Vo_correlated, rho_min, 1.0) : 0.0;
  const double alpha = out.Vo_correlated * (1.0 - out.wheel_correlation);
  const double beta = out.Vo_correlated * out.wheel_correlation;
  for (OdometrySeriesResult& s : out.series) {
    const Eigen::Vector3d unit_com = s.model_correlated;
    s.model_correlated = alpha * s.model_independent + beta * unit_com;
    s.model_independent *= out.Vo;
  }
  return out;
}

}  // namespace omniloc
