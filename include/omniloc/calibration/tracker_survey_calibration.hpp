#pragma once
// A tracker calibration table from a grid survey (thesis 3.3, steps 1-3).

#include <Eigen/Core>
#include <optional>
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
  /// point's own mean, and the grid means blended to it) and the part placement_std_m
  /// explains (the check point's own placement, and the grid points' carried there); 0
  /// without check points.
  double residual_std_m = 0.0;
  /// Per axis: how far the survey's probe stood from its nominal points, estimated from the
  /// mesh's roughness (errors white from point to point on a smooth field) and the check
  /// points (docs/calibration.md); 0 on a grid too small to tell.
  double placement_std_m = 0.0;
  /// The noise's correlation from one reading to the next, pooled over every point and both
  /// axes (each point's mean taken off), and how many pairs it was taken from.
  double noise_lag1_correlation = 0.0;
  std::size_t noise_pairs = 0;
  /// Its correlation time [s] (noiseCorrelationTime), when the caller knows the readings'
  /// interval; 0 otherwise.
  double noise_correlation_time_s = 0.0;
  double rms_raw_m = 0.0;        ///< RMS 2-D error of all raw check (or grid) readings
  double rms_corrected_m = 0.0;  ///< RMS 2-D error of the corrected check readings
};

/// The survey probe's placement variance per axis as the roughness of a grid's mesh of mean
/// readings shows it. Divided differences of order kPlacementRoughnessOrder along every grid
/// line (row and column), each normalised to unit norm: they vanish on any polynomial of lower
/// degree, so a smooth distortion field leaves little in them, while placement errors (white
/// from point to point) pass whole, so the mean of their squares per axis is sigma_p^2 (the
/// share of the means' own noise, from the reading counts, is taken off). The differences are
/// taken back to the world frame through the linear part of the mesh's least-squares affine
/// fit (the field's 1.6 % scale is 3 % in variance).
struct MeshRoughness {
  double variance = 0.0;  ///< [m^2] per axis; may come out < 0 (the noise share taken off)
  /// Its chi-square degrees of freedom: the differences overlap, so fewer than their number
  /// (count^2 / tr(F^2) per axis, F the sum of the stencils' outer products).
  double dof = 0.0;
  bool measured = false;  ///< false: no grid line has enough points
};
inline constexpr int kPlacementRoughnessOrder = 3;
MeshRoughness meshRoughness(const TrackerGrid& grid);

/// Builds the table from readings at every point of the rectilinear grid xs x ys (grid given
/// in j * nx + i order) and, optionally, check points off the grid. Throws
/// std::invalid_argument naming the problem when the survey cannot support a table: a grid
/// point with fewer than 2 readings, a missing point, readings that fold the mesh.
TrackerSurveyCalibration calibrateTrackerSurvey(
    const std::vector<double>& xs, const std::vector<double>& ys,
    const std::vector<SurveyReadings>& grid_points, const std::vector<SurveyReadings>& check_points,
    TrackerInterpolation interpolation = TrackerInterpolation::kCurvatureCorrected);

/// The correlation time T [s] of first-order Gauss-Markov noise whose readings reading_interval_s
/// apart correlate by lag1: T = -interval / ln(lag1). 0 (white) when lag1 is not above what
/// white noise gives at 99.9 % (3.09 / sqrt(pairs)): a survey that cannot tell its noise from
/// white claims none.
double noiseCorrelationTime(double lag1, std::size_t pairs, double reading_interval_s);

/// The thesis's residual systematic error of its table, per axis [m].
inline constexpr double kThesisTrackerSystematicStd_m = 0.03;

/// The residual a table claims unless told otherwise: the std its survey's check points
/// measured, shaped like interpolation error; without a measurement (no check points) the
/// thesis's 3 cm per axis, the same everywhere, rather than a claim that the table is exact.
struct TableResidual {
  double std_m;
  ResidualShape shape;
};
TableResidual defaultTableResidual(std::optional<double> measured_std_m);

/// The table a survey yields: its grid with the interpolation its residual was measured with,
/// and defaultTableResidual of that residual (`shape`, when given, replaces its shape).
TrackerCalibration tableFromSurvey(const TrackerSurveyCalibration& calibration,
                                   std::optional<ResidualShape> shape = std::nullopt);

}  // namespace omniloc
