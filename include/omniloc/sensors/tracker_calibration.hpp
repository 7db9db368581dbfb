#pragma once
// The magnetic tracker's calibration table (thesis 3.3, eqs. 3.21-3.24).

#include <Eigen/Core>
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

  int nx() const { return static_cast<int>(xs.size()); }
  int ny() const { return static_cast<int>(ys.size()); }
  /// Throws std::invalid_argument naming what is wrong (sizes, order, non-finite values, a
  /// covariance that is not symmetric positive semi-definite, a folded mesh).
  void validate() const;
};

/// The thesis's 7 x 7 grid: 0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.0 m on each axis.
std::vector<double> thesisGridAxis();

/// A corrected fix: position in the world frame and its covariance.
struct CorrectedFix {
  Eigen::Vector2d p_world;
  Eigen::Matrix2d covariance;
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
  TrackerCalibration(TrackerGrid grid, double systematic_std_m);

  std::optional<CorrectedFix> correct(const Eigen::Vector2d& raw) const;

  const TrackerGrid& grid() const { return grid_; }
  double systematicStd() const { return systematic_std_m_; }

 private:
  struct CellSolution {
    double s;
    double t;
    Eigen::Matrix2d dm_dst;  ///< d(measured)/d(s, t)
  };
  std::optional<CellSolution> solveInCell(int i, int j, const Eigen::Vector2d& raw) const;
  const Eigen::Vector2d& m(int i, int j) const { return grid_.measured[j * grid_.nx() + i]; }
  const Eigen::Matrix2d& c(int i, int j) const { return grid_.covariance[j * grid_.nx() + i]; }

  TrackerGrid grid_;
  double systematic_std_m_;
  /// Bounding boxes of the measured cells, for a cheap first test.
  std::vector<Eigen::Vector4d> boxes_;  ///< min x, min y, max x, max y
};

}  // namespace omniloc
