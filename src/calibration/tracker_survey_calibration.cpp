#include "omniloc/calibration/tracker_survey_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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

}  // namespace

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
  if (check_points.empty()) {
    out.rms_raw_m = std::sqrt(raw_sum / static_cast<double>(raw_count));
    return out;
  }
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
    for (const Eigen::Vector2d& r : point.readings) {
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
  // the residuals' variance is taken off, leaving the table's systematic error.
  out.residual_std_m = std::sqrt(std::max(0.0, residual_sum - noise_sum) /
                                 (2.0 * static_cast<double>(out.check_residuals.size())));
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
  return TrackerCalibration(calibration.grid, residual.std_m,
                            {shape.value_or(residual.shape), calibration.interpolation});
}

}  // namespace omniloc
