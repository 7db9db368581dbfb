#pragma once
// The magnetic tracker's calibration table (thesis 3.3, eqs. 3.21-3.24).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

namespace omniloc {

/// A surveyed rectilinear grid: the true point (xs[i], ys[j]) was read by the tracker with
/// mean measured[j * nx + i] and covariance covariance[j * nx + i] (world frame, metres).
struct TrackerGrid {
  std::vector<double> xs;  ///< strictly increasing [m]
  std::vector<double> ys;  ///< strictly increasing [m]
  std::vector<Eigen::Vector2d> measured;
  std::vector<Eigen::Matrix2d> covariance;
  /// How many readings each mean was taken from (empty: unknown, the means taken as exact).
  /// A mean of n readings is off by covariance / n, the same for every fix near it.
  std::vector<int> readings;

  int nx() const { return static_cast<int>(xs.size()); }
  int ny() const { return static_cast<int>(ys.size()); }
  /// Throws std::invalid_argument naming what is wrong (sizes, order, non-finite values, a
  /// covariance that is not symmetric positive semi-definite, a folded mesh).
  void validate() const;
};

/// The thesis's 7 x 7 grid: 0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.0 m on each axis.
std::vector<double> thesisGridAxis();

/// A corrected fix: position in the world frame, the covariance of its noise, and the std of
/// the table's systematic residual at that point (per axis): the interpolation residual
/// (ResidualShape), the survey probe's placement error carried to the point by the table's
/// interpolation (TrackerTableOptions::placement_std_m) and, when the grid knows its reading
/// counts, the error of the survey's means interpolated to the point. The residual is the same
/// for every
/// fix at one place, so it is kept apart from the noise: a filter can model it as a bias state
/// (AbsoluteFilter) or, as the thesis did, add its variance to every fix.
struct CorrectedFix {
  Eigen::Vector2d p_world;
  Eigen::Matrix2d covariance;
  double systematic_std_m = 0.0;
};

/// How the residual systematic error varies over a cell.
enum class ResidualShape {
  /// As interpolation of a smooth field errs within a cell: zero at the survey points, largest
  /// mid-cell, with std proportional to sqrt((s (1 - s))^2 + (t (1 - t))^2) at cell
  /// coordinates (s, t), and the given std (what the survey's check points measure) at every
  /// cell's centre. Not scaled by the cell's size: in a field of even curvature the error grows
  /// with h^2, but a lab's metal is in its walls, where the thesis's grid has its small cells,
  /// and over simulated labs the actual residual at small and large cells' centres is about
  /// the same (TrackerCalibration.ResidualStdFitsSmallAndLargeCellsAlike).
  kInterpolation,
  kUniform,  ///< the same std everywhere (the thesis's 3 cm)
};

/// How a reading is mapped back inside its cell.
enum class TrackerInterpolation {
  kBilinear,  ///< the thesis: invert the cell's bilinear map
  /// Beyond the thesis: the bilinear map misses a smooth field T by about
  /// E = -(hx^2 s (1 - s) T_xx + hy^2 t (1 - t) T_yy) / 2. The mesh itself gives T_xx and T_yy
  /// (second differences of the measured points along each grid line, interpolated over the
  /// cell), so the reading is inverted as Bilinear^-1(raw - E). On the simulated lab this cuts
  /// the interpolation error three to four times, from the same survey.
  kCurvatureCorrected,
};

struct TrackerTableOptions {
  ResidualShape residual_shape = ResidualShape::kInterpolation;
  TrackerInterpolation interpolation = TrackerInterpolation::kCurvatureCorrected;
  /// Per axis: how far the survey's probe stood from each grid point [m] (0: exactly there).
  /// A misplaced probe puts its grid point's mean reading at the wrong place, the same for
  /// every fix near it and independent from point to point, so it adds to the survey means'
  /// own error (see CorrectedFix).
  double placement_std_m = 0.0;
  /// Correlation time of the tracker's noise as the survey saw it [s] (first-order
  /// Gauss-Markov from reading to reading; 0: white, or not measured). A property of the
  /// sensor that the table's survey measures, not of the correction: the estimator weighs
  /// consecutive fixes by it (FusionSettings::tracker_noise_correlation_time_s).
  double noise_correlation_time_s = 0.0;
};

/// T^-1 by the look-up table: a raw reading is located in the distorted mesh of measured grid
/// points, and that cell's bilinear map (true cell -> measured cell) is inverted by Newton's
/// method. The covariance of the corrected fix is the grid covariance interpolated with the
/// same weights, propagated through the inverse map's Jacobian (Theorem 1 of Appendix A), plus
/// the residual systematic error. A reading outside the measured mesh returns nullopt: the
/// table has no information there, and extrapolating a distortion field is a guess; callers
/// count these rejections.
class TrackerCalibration {
 public:
  /// systematic_std_m: the residual's std at the cell centres (kInterpolation) or everywhere
  /// (kUniform) [m].
  TrackerCalibration(TrackerGrid grid, double systematic_std_m, TrackerTableOptions options = {});

  std::optional<CorrectedFix> correct(const Eigen::Vector2d& raw) const;

  const TrackerGrid& grid() const { return grid_; }
  double systematicStd() const { return systematic_std_m_; }
  const TrackerTableOptions& options() const { return options_; }
  /// The residual's std at cell coordinates (s, t) of any cell [m] (see ResidualShape).
  double systematicStdAt(double s, double t) const;
  /// The sum of the squared weights with which the grid points' values enter the table's map
  /// at (s, t) of cell (i, j): the bilinear weights and, with kCurvatureCorrected, the
  /// curvature's three-point differences. A white error of variance v at every grid point
  /// moves the corrected fix there by variance v times this, per axis.
  double nodeGain2(int i, int j, double s, double t) const;
  /// A std per axis for how far a raw reading may lie from the true point near the mesh [m]:
  /// the length of the largest correction the table makes on its grid (|mean reading - survey
  /// point|) combined with the grid's largest noise std. Measured on the grid, so beyond the
  /// mesh it is a yardstick, not a bound. A reading off the mesh cannot be corrected, but one
  /// farther from a prediction than this explains is an outlier (Estimator counts it gated).
  double rawErrorBound() const { return raw_error_bound_m_; }

 private:
  struct CellSolution {
    double s;
    double t;
    Eigen::Matrix2d dm_dst;  ///< d(measured)/d(s, t)
  };
  /// Inverts the bilinear map of cell (i, j) at `raw` (Newton from (s, t); the map continued
  /// beyond the cell where the solution lies outside it).
  CellSolution invertCellMap(int i, int j, const Eigen::Vector2d& raw, double s = 0.5,
                             double t = 0.5) const;
  /// The same, nullopt when the solution lies outside the cell.
  std::optional<CellSolution> solveInCell(int i, int j, const Eigen::Vector2d& raw) const;
  /// Index (j * (nx - 1) + i) of the true grid's cell holding `raw`, clamped to the grid.
  int guessCell(const Eigen::Vector2d& raw) const;
  /// Variance per axis of the survey means' own error at (s, t) of cell (i, j), in the world
  /// frame [m^2]; 0 when the grid has no reading counts.
  double surveyMeanVariance(int i, int j, double s, double t,
                            const Eigen::Matrix2d& J_inverse) const;
  /// E(s, t) of TrackerInterpolation::kCurvatureCorrected, in measurement space, and
  /// optionally dE/d(s, t).
  Eigen::Vector2d interpolationError(int i, int j, double s, double t,
                                     Eigen::Matrix2d* dE_dst = nullptr) const;
  const Eigen::Vector2d& m(int i, int j) const { return grid_.measured[j * grid_.nx() + i]; }
  /// The grid indices of cell (i, j)'s corners (00, 10, 01, 11) and their bilinear weights at
  /// (s, t).
  struct Corners {
    std::array<std::size_t, 4> k;
    std::array<double, 4> w;
    /// The corners' entries of a per-grid-point vector, bilinearly blended.
    template <typename T>
    T blend(const std::vector<T>& values) const {
      T sum = w[0] * values[k[0]];
      for (int c = 1; c < 4; ++c) {
        sum += w[c] * values[k[c]];
      }
      return sum;
    }
  };
  Corners corners(int i, int j, double s, double t) const;

  TrackerGrid grid_;
  double systematic_std_m_;
  TrackerTableOptions options_;
  double raw_error_bound_m_ = 0.0;
  /// Second derivatives of the measured mesh along x and along y at every grid point
  /// (measurement space per true m^2), for kCurvatureCorrected.
  std::vector<Eigen::Vector2d> curvature_xx_;
  std::vector<Eigen::Vector2d> curvature_yy_;
  /// Bounding boxes of the measured cells, for a cheap first test.
  std::vector<Eigen::Vector4d> boxes_;  ///< min x, min y, max x, max y
};

}  // namespace omniloc
