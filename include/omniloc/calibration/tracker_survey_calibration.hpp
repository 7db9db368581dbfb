#pragma once
// A tracker calibration table from a grid survey (thesis 3.3, steps 1-3).

#include <Eigen/Core>
#include <vector>

#include "omniloc/sensors/tracker_calibration.hpp"

namespace omniloc {

/// Readings taken while the tracker stood at a known point.
struct SurveyReadings {
  Eigen::Vector2d p_true;
  std::vector<Eigen::Vector2d> readings;
};

struct TrackerSurveyCalibration {
  TrackerGrid grid;  ///< mean and covariance of the readings at every grid point
  /// How the check points were corrected; residual_std_m holds for this interpolation only.
  TrackerInterpolation interpolation = TrackerInterpolation::kCurvatureCorrected;
  /// Errors of corrected check-point readings (mean of each point's corrected readings minus
  /// its true position): what the table leaves, the residual systematic error.
  std::vector<Eigen::Vector2d> check_residuals;
  /// Per axis: the RMS of check_residuals less the part the survey's noise explains (each check
  /// point's own mean, and the grid means blended to it); 0 without check points.
  double residual_std_m = 0.0;
  double rms_raw_m = 0.0;        ///< RMS 2-D error of all raw check (or grid) readings
  double rms_corrected_m = 0.0;  ///< RMS 2-D error of the corrected check readings
};

/// Builds the table from readings at every point of the rectilinear grid xs x ys (grid given
/// in j * nx + i order) and, optionally, check points off the grid. Throws
/// std::invalid_argument naming the problem when the survey cannot support a table: a grid
/// point with fewer than 2 readings, a missing point, readings that fold the mesh.
TrackerSurveyCalibration calibrateTrackerSurvey(
    const std::vector<double>& xs, const std::vector<double>& ys,
    const std::vector<SurveyReadings>& grid_points, const std::vector<SurveyReadings>& check_points,
    TrackerInterpolation interpolation = TrackerInterpolation::kCurvatureCorrected);

/// The table a survey yields: its grid, its measured residual (0 without check points) with
/// the interpolation it was measured with, and `shape` for how the residual varies.
TrackerCalibration tableFromSurvey(const TrackerSurveyCalibration& calibration,
                                   ResidualShape shape = ResidualShape::kInterpolation);

}  // namespace omniloc
