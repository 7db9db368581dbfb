#include "omniloc/calibration/tracker_survey_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace omniloc {

namespace {

void meanAndCovariance(const std::vector<Eigen::Vector2d>& readings, Eigen::Vector2d& mean,
                       Eigen::Matrix2d& covariance) {
  mean.setZero();
  for (const Eigen::Vector2d& r : readings) {
    mean += r;
  }
  mean /= static_cast<double>(readings.size());
  covariance.setZero();
  for (const Eigen::Vector2d& r : readings) {
    covariance += (r - mean) * (r - mean).transpose();
  }
  covariance /= static_cast<double>(readings.size() - 1);
}

/// Two-sided 99.9 % normal quantile: how far the roughness's and the check points' placement
/// estimates may differ by chance.
constexpr double kAgreementZ = 3.29;

}  // namespace

MeshRoughness meshRoughness(const TrackerGrid& grid) {
  grid.validate();
  constexpr int order = kPlacementRoughnessOrder;
  const int nx = grid.nx();
  const int ny = grid.ny();
  const int n = nx * ny;
  Eigen::MatrixXd X(n, 3);
  Eigen::MatrixXd M(n, 2);
  for (int k = 0; k < n; ++k) {
    X.row(k) << 1.0, grid.xs[k % nx], grid.ys[k / nx];
    M.row(k) = grid.measured[k].transpose();
  }
  const Eigen::MatrixXd coefficients = X.colPivHouseholderQr().solve(M);  // 3 x 2
  const Eigen::Matrix2d A = coefficients.bottomRows<2>().transpose();     // m = a + A p
  const Eigen::Matrix2d A_inverse = A.inverse();
  struct Stencil {
    std::vector<int> k;
    std::vector<double> c;
  };
  std::vector<Stencil> stencils;
  const auto addLine = [&](const std::vector<double>& axis, const auto& index) {
    const int length = static_cast<int>(axis.size());
    for (int start = 0; start + order < length; ++start) {
      Stencil stencil;
      double norm2 = 0.0;
      for (int a = 0; a <= order; ++a) {
        double c = 1.0;
        for (int b = 0; b <= order; ++b) {
          if (b != a) {
            c /= axis[start + a] - axis[start + b];
          }
        }
        stencil.k.push_back(index(start + a));
        stencil.c.push_back(c);
        norm2 += c * c;
      }
      for (double& c : stencil.c) {
        c /= std::sqrt(norm2);
      }
      stencils.push_back(std::move(stencil));
    }
  };
  for (int j = 0; j < ny; ++j) {
    addLine(grid.xs, [&](int i) { return j * nx + i; });
  }
  for (int i = 0; i < nx; ++i) {
    addLine(grid.ys, [&](int j) { return j * nx + i; });
  }
  MeshRoughness out;
  if (stencils.empty()) {
    return out;
  }
  double sum = 0.0;
  std::map<std::pair<int, int>, double> form;  // sum of c c^T over the stencils
  for (const Stencil& stencil : stencils) {
    Eigen::Vector2d r = Eigen::Vector2d::Zero();
    Eigen::Matrix2d noise = Eigen::Matrix2d::Zero();
    for (std::size_t a = 0; a < stencil.k.size(); ++a) {
      const int k = stencil.k[a];
      const double c = stencil.c[a];
      r += c * grid.measured[k];
      if (!grid.readings.empty()) {
        noise += c * c / grid.readings[k] * grid.covariance[k];
      }
      for (std::size_t b = 0; b < stencil.k.size(); ++b) {
        form[{k, stencil.k[b]}] += c * stencil.c[b];
      }
    }
    sum +=
        0.5 * ((A_inverse * r).squaredNorm() - (A_inverse * noise * A_inverse.transpose()).trace());
  }
  const double count = static_cast<double>(stencils.size());
  // Per axis the estimate is d^T F d / count, F = sum c c^T: its variance is 2 sigma_p^4
  // tr(F^2) / count^2 and the two axes are independent, which is what a chi-square with
  // count^2 / tr(F^2) degrees of freedom per axis has.
  double trace_F2 = 0.0;
  for (const auto& entry : form) {
    trace_F2 += entry.second * entry.second;
  }
  out.variance = sum / count;
  out.dof = 2.0 * count * count / trace_F2;
  out.measured = true;
  return out;
}

namespace {

/// The readings' correlation from one to the next: sum d_k . d_k+1 / sum |d_k|^2 over every
/// point (d the reading less its point's mean), both axes pooled.
void noiseLag1(const std::vector<SurveyReadings>& grid_points,
               const std::vector<SurveyReadings>& check_points, TrackerSurveyCalibration& out) {
  double products = 0.0;
  double squares = 0.0;
  for (const auto* points : {&grid_points, &check_points}) {
    for (const SurveyReadings& point : *points) {
      if (point.readings.size() < 2) {
        continue;
      }
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (const Eigen::Vector2d& r : point.readings) {
        mean += r;
      }
      mean /= static_cast<double>(point.readings.size());
      for (std::size_t k = 0; k < point.readings.size(); ++k) {
        const Eigen::Vector2d d = point.readings[k] - mean;
        squares += d.squaredNorm();
        if (k + 1 < point.readings.size()) {
          products += d.dot(point.readings[k + 1] - mean);
          out.noise_pairs += 2;  // one per axis
        }
      }
    }
  }
  out.noise_lag1_correlation = squares > 0.0 ? products / squares : 0.0;
}

}  // namespace

double noiseCorrelationTime(double lag1, std::size_t pairs, double reading_interval_s) {
  constexpr double kZ999OneSided = 3.090232306167813;
  if (pairs == 0 || !(reading_interval_s > 0.0) ||
      !(lag1 > kZ999OneSided / std::sqrt(static_cast<double>(pairs))) || !(lag1 < 1.0)) {
    return 0.0;
  }
  return -reading_interval_s / std::log(lag1);
}

TrackerSurveyCalibration calibrateTrackerSurvey(const std::vector<double>& xs,
                                                const std::vector<double>& ys,
                                                const std::vector<SurveyReadings>& grid_points,
                                                const std::vector<SurveyReadings>& check_points,
                                                TrackerInterpolation interpolation) {
  const std::size_t n = xs.size() * ys.size();
  if (grid_points.size() != n) {
    throw std::invalid_argument("tracker survey: the grid has " + std::to_string(n) +
                                " points but the survey has readings at " +
                                std::to_string(grid_points.size()));
  }
  TrackerSurveyCalibration out;
  noiseLag1(grid_points, check_points, out);
  out.grid.xs = xs;
  out.grid.ys = ys;
  out.grid.measured.resize(n);
  out.grid.covariance.resize(n);
  out.grid.readings.resize(n);
  double raw_sum = 0.0;
  std::size_t raw_count = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const SurveyReadings& point = grid_points[k];
    const Eigen::Vector2d expected(xs[k % xs.size()], ys[k / xs.size()]);
    if ((point.p_true - expected).norm() > 1e-6) {
      throw std::invalid_argument("tracker survey: point " + std::to_string(k) + " is at (" +
                                  std::to_string(point.p_true.x()) + ", " +
                                  std::to_string(point.p_true.y()) + "), not at its grid position");
    }
    if (point.readings.size() < 2) {
      throw std::invalid_argument("tracker survey: grid point (" + std::to_string(expected.x()) +
                                  ", " + std::to_string(expected.y()) + ") has " +
                                  std::to_string(point.readings.size()) +
                                  " readings; a mean and covariance need at least 2");
    }
    meanAndCovariance(point.readings, out.grid.measured[k], out.grid.covariance[k]);
    out.grid.readings[k] = static_cast<int>(point.readings.size());
    for (const Eigen::Vector2d& r : point.readings) {
      raw_sum += (r - point.p_true).squaredNorm();
      ++raw_count;
    }
  }
  out.interpolation = interpolation;
  const TrackerCalibration table(out.grid, 0.0, {ResidualShape::kUniform, interpolation});
  const MeshRoughness roughness = meshRoughness(out.grid);
  const double rough_variance = std::max(0.0, roughness.variance);
  out.placement_std_m = std::sqrt(rough_variance);
  if (check_points.empty()) {
    out.rms_raw_m = std::sqrt(raw_sum / static_cast<double>(raw_count));
    return out;
  }
  // The same grid with a unit placement error and exact means: its systematic variance at a
  // point is how much of the grid points' placement the table carries there.
  TrackerGrid unit_grid = out.grid;
  unit_grid.readings.clear();
  const TrackerCalibration unit_placement(unit_grid, 0.0,
                                          {ResidualShape::kUniform, interpolation, 1.0});
  double gain_sum = 0.0;
  raw_sum = 0.0;
  raw_count = 0;
  double corrected_sum = 0.0;
  std::size_t corrected_count = 0;
  double residual_sum = 0.0;
  double noise_sum = 0.0;  // what the survey's noise alone puts into the residuals
  for (const SurveyReadings& point : check_points) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    std::size_t used = 0;
    double reading_variance = 0.0;  // per axis, of one corrected reading
    double means_variance = 0.0;    // per axis, of the grid means blended to the point
    Eigen::Vector2d raw_mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& r : point.readings) {
      raw_mean += r;
      raw_sum += (r - point.p_true).squaredNorm();
      ++raw_count;
      if (const auto fix = table.correct(r)) {
        corrected_sum += (fix->p_world - point.p_true).squaredNorm();
        ++corrected_count;
        mean += fix->p_world;
        ++used;
        reading_variance += 0.5 * fix->covariance.trace();
        means_variance += fix->systematic_std_m * fix->systematic_std_m;
      }
    }
    if (used > 0) {
      const double count = static_cast<double>(used);
      if (const auto unit =
              unit_placement.correct(raw_mean / static_cast<double>(point.readings.size()))) {
        gain_sum += unit->systematic_std_m * unit->systematic_std_m;
      }
      const Eigen::Vector2d residual = mean / count - point.p_true;
      out.check_residuals.push_back(residual);
      residual_sum += residual.squaredNorm();
      noise_sum += 2.0 * (reading_variance / count / count + means_variance / count);
    }
  }
  out.rms_raw_m = std::sqrt(raw_sum / static_cast<double>(raw_count));
  if (corrected_count == 0) {
    throw std::invalid_argument("tracker survey: no check reading falls inside the grid");
  }
  out.rms_corrected_m = std::sqrt(corrected_sum / static_cast<double>(corrected_count));
  // The check point's own mean and the grid means blended there are noisy too; their share of
  // the residuals' variance is taken off, leaving the table's systematic error and the
  // placement errors: the check point's own, and the grid points' carried there.
  const double checks = static_cast<double>(out.check_residuals.size());
  const double measured = std::max(0.0, residual_sum - noise_sum) / (2.0 * checks);
  // Per unit placement variance, the check residuals carry the check point's own placement
  // and the grid points' as the table carries them there.
  const double placement_share = 1.0 + gain_sum / checks;
  const double from_checks = measured / placement_share;  // placement variance if all of it
  const double check_dof = 2.0 * checks;
  // Both are estimates of the placement variance, each with its own bias: the roughness
  // carries the field's own (about a millimetre on the simulated labs, the bumps being as
  // wide as a cell or two), the check points the table's interpolation error. Where they
  // agree within their chi-square spread (log of a chi-square mean: variance 2 / dof), both
  // see placement and nothing else, and are pooled by their degrees of freedom. Where the
  // roughness is more than the check points allow, it is the field's, and placement is below
  // what the survey can tell: 0, the checks' variance all the table's. Where it is less, the
  // check points saw more than placement: the rest is the table's residual.
  double placement_variance = 0.0;
  double shaped_variance = measured;
  if (roughness.measured && rough_variance > 0.0 && from_checks > 0.0) {
    const double z =
        std::log(rough_variance / from_checks) / std::sqrt(2.0 / roughness.dof + 2.0 / check_dof);
    if (z < -kAgreementZ) {
      placement_variance = rough_variance;
      shaped_variance = measured - placement_share * placement_variance;
    } else if (z <= kAgreementZ) {
      placement_variance =
          (roughness.dof * rough_variance + check_dof * from_checks) / (roughness.dof + check_dof);
      shaped_variance = 0.0;
    }
  }
  out.placement_std_m = std::sqrt(placement_variance);
  out.residual_std_m = std::sqrt(shaped_variance);
  return out;
}

TableResidual defaultTableResidual(std::optional<double> measured_std_m) {
  if (measured_std_m) {
    return {*measured_std_m, ResidualShape::kInterpolation};
  }
  return {kThesisTrackerSystematicStd_m, ResidualShape::kUniform};
}

TrackerCalibration tableFromSurvey(const TrackerSurveyCalibration& calibration,
                                   std::optional<ResidualShape> shape) {
  const TableResidual residual = defaultTableResidual(
      calibration.check_residuals.empty() ? std::nullopt
                                          : std::optional<double>(calibration.residual_std_m));
  return TrackerCalibration(
      calibration.grid, residual.std_m,
      {shape.value_or(residual.shape), calibration.interpolation, calibration.placement_std_m,
       calibration.noise_correlation_time_s});
}

}  // namespace omniloc
