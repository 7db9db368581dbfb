#include "omniloc/sensors/tracker_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace omniloc {

namespace {

void requireIncreasing(const std::vector<double>& axis, const char* name) {
  if (axis.size() < 2) {
    throw std::invalid_argument(std::string("tracker grid: ") + name + " needs >= 2 values");
  }
  for (std::size_t i = 0; i < axis.size(); ++i) {
    if (!std::isfinite(axis[i]) || (i > 0 && !(axis[i] > axis[i - 1]))) {
      throw std::invalid_argument(std::string("tracker grid: ") + name +
                                  " must be finite and strictly increasing");
    }
  }
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

std::vector<double> thesisGridAxis() {
  return {0.0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.0};
}

void TrackerGrid::validate() const {
  requireIncreasing(xs, "xs");
  requireIncreasing(ys, "ys");
  const std::size_t n = xs.size() * ys.size();
  if (measured.size() != n || covariance.size() != n) {
    throw std::invalid_argument(
        "tracker grid: expected " + std::to_string(n) + " measured points and covariances, got " +
        std::to_string(measured.size()) + " and " + std::to_string(covariance.size()));
  }
  if (!readings.empty() && readings.size() != n) {
    throw std::invalid_argument("tracker grid: expected " + std::to_string(n) +
                                " reading counts, got " + std::to_string(readings.size()));
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::string where = " at grid point (" + std::to_string(k % xs.size()) + ", " +
                              std::to_string(k / xs.size()) + ")";
    if (!measured[k].allFinite() || !covariance[k].allFinite()) {
      throw std::invalid_argument("tracker grid: non-finite value" + where);
    }
    if (!readings.empty() && readings[k] < 1) {
      throw std::invalid_argument("tracker grid: fewer than 1 reading" + where);
    }
    const Eigen::Matrix2d& C = covariance[k];
    // Both diagonal entries: with C(0, 0) = 0 the determinant is -C(0, 1)^2 <= 0 whatever
    // C(1, 1) is, so it alone does not tell a negative variance.
    if (std::abs(C(0, 1) - C(1, 0)) > 1e-12 * (1.0 + C.norm()) || C(0, 0) < 0.0 || C(1, 1) < 0.0 ||
        C.determinant() < -1e-18) {
      throw std::invalid_argument("tracker grid: covariance not symmetric PSD" + where);
    }
  }
  // Each measured cell must keep its orientation (the distortion may bend the mesh, not fold
  // it), or the inverse map is not unique.
  for (int j = 0; j + 1 < ny(); ++j) {
    for (int i = 0; i + 1 < nx(); ++i) {
      const Eigen::Vector2d& a = measured[j * nx() + i];
      const Eigen::Vector2d& b = measured[j * nx() + i + 1];
      const Eigen::Vector2d& d = measured[(j + 1) * nx() + i];
      const Eigen::Vector2d& e = measured[(j + 1) * nx() + i + 1];
      // The quad a -> b -> e -> d must stay convex and counter-clockwise.
      if (cross(b - a, e - b) <= 0.0 || cross(e - b, d - e) <= 0.0 || cross(d - e, a - d) <= 0.0 ||
          cross(a - d, b - a) <= 0.0) {
        throw std::invalid_argument("tracker grid: measured cell (" + std::to_string(i) + ", " +
                                    std::to_string(j) + ") is folded");
      }
    }
  }
}

namespace {

/// Square of the interpolation residual's shape at cell coordinates (s, t), 1 at the centre.
double interpolationShape2(double s, double t) {
  const double ex = s * (1.0 - s);
  const double ey = t * (1.0 - t);
  return (ex * ex + ey * ey) / 0.125;
}

/// Second derivative of the points value(k) at coordinates x[k], k = 0 .. n-1, written to
/// out(k): three-point differences inside, the neighbour's value at the two ends (zero when
/// n < 3, where a line has no curvature to measure).
template <typename Value, typename Out>
void secondDifferences(const std::vector<double>& x, Value value, Out out) {
  const int n = static_cast<int>(x.size());
  if (n < 3) {
    for (int k = 0; k < n; ++k) {
      out(k) = Eigen::Vector2d::Zero();
    }
    return;
  }
  for (int k = 1; k + 1 < n; ++k) {
    const double h0 = x[k] - x[k - 1];
    const double h1 = x[k + 1] - x[k];
    out(k) = 2.0 * ((value(k + 1) - value(k)) / h1 - (value(k) - value(k - 1)) / h0) / (h0 + h1);
  }
  out(0) = Eigen::Vector2d(out(1));
  out(n - 1) = Eigen::Vector2d(out(n - 2));
}

}  // namespace

TrackerCalibration::TrackerCalibration(TrackerGrid grid, double systematic_std_m,
                                       TrackerTableOptions options)
    : grid_(std::move(grid)), systematic_std_m_(systematic_std_m), options_(options) {
  grid_.validate();
  if (!(std::isfinite(systematic_std_m) && systematic_std_m >= 0.0)) {
    throw std::invalid_argument("tracker calibration: systematic std must be finite and >= 0");
  }
  if (!(std::isfinite(options_.placement_std_m) && options_.placement_std_m >= 0.0)) {
    throw std::invalid_argument("tracker calibration: placement std must be finite and >= 0");
  }
  if (!(std::isfinite(options_.noise_correlation_time_s) &&
        options_.noise_correlation_time_s >= 0.0)) {
    throw std::invalid_argument(
        "tracker calibration: noise correlation time must be finite and >= 0");
  }
  for (int j = 0; j + 1 < grid_.ny(); ++j) {
    for (int i = 0; i + 1 < grid_.nx(); ++i) {
      Eigen::Vector4d box(m(i, j).x(), m(i, j).y(), m(i, j).x(), m(i, j).y());
      for (const Eigen::Vector2d* p : {&m(i + 1, j), &m(i, j + 1), &m(i + 1, j + 1)}) {
        box(0) = std::min(box(0), p->x());
        box(1) = std::min(box(1), p->y());
        box(2) = std::max(box(2), p->x());
        box(3) = std::max(box(3), p->y());
      }
      boxes_.push_back(box);
    }
  }
  const int nx = grid_.nx();
  double largest_correction_m = 0.0;
  double largest_noise_variance = 0.0;
  for (int j = 0; j < grid_.ny(); ++j) {
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector2d truth(grid_.xs[i], grid_.ys[j]);
      largest_correction_m = std::max(largest_correction_m, (m(i, j) - truth).norm());
      const Eigen::Matrix2d& C = grid_.covariance[j * nx + i];
      largest_noise_variance = std::max({largest_noise_variance, C(0, 0), C(1, 1)});
    }
  }
  raw_error_bound_m_ =
      std::sqrt(largest_correction_m * largest_correction_m + largest_noise_variance);
  curvature_xx_.resize(grid_.measured.size());
  curvature_yy_.resize(grid_.measured.size());
  for (int j = 0; j < grid_.ny(); ++j) {
    secondDifferences(
        grid_.xs, [&](int i) { return m(i, j); },
        [&](int i) -> Eigen::Vector2d& { return curvature_xx_[j * nx + i]; });
  }
  for (int i = 0; i < nx; ++i) {
    secondDifferences(
        grid_.ys, [&](int j) { return m(i, j); },
        [&](int j) -> Eigen::Vector2d& { return curvature_yy_[j * nx + i]; });
  }
}

TrackerCalibration::Corners TrackerCalibration::corners(int i, int j, double s, double t) const {
  const std::size_t k00 = static_cast<std::size_t>(j * grid_.nx() + i);
  const std::size_t k01 = k00 + static_cast<std::size_t>(grid_.nx());
  return {{k00, k00 + 1, k01, k01 + 1}, {(1 - s) * (1 - t), s * (1 - t), (1 - s) * t, s * t}};
}

Eigen::Vector2d TrackerCalibration::interpolationError(int i, int j, double s, double t,
                                                       Eigen::Matrix2d* dE_dst) const {
  const Corners q = corners(i, j, s, t);
  // Named copies rather than a structured binding: the lambdas below capture them, which
  // clang before 16 rejects for bindings (C++20 allows it).
  const std::size_t k00 = q.k[0], k10 = q.k[1], k01 = q.k[2], k11 = q.k[3];
  // The curvatures blended over the cell, and their slopes in s and t.
  const auto slopeS = [&](const std::vector<Eigen::Vector2d>& v) {
    return ((1 - t) * (v[k10] - v[k00]) + t * (v[k11] - v[k01])).eval();
  };
  const auto slopeT = [&](const std::vector<Eigen::Vector2d>& v) {
    return ((1 - s) * (v[k01] - v[k00]) + s * (v[k11] - v[k10])).eval();
  };
  const double ax = grid_.xs[i + 1] - grid_.xs[i];
  const double ay = grid_.ys[j + 1] - grid_.ys[j];
  const double wx = 0.5 * ax * ax;  // E = -(wx s (1 - s) Cxx + wy t (1 - t) Cyy)
  const double wy = 0.5 * ay * ay;
  const Eigen::Vector2d Cxx = q.blend(curvature_xx_);
  const Eigen::Vector2d Cyy = q.blend(curvature_yy_);
  if (dE_dst != nullptr) {
    dE_dst->col(0) = -(wx * (1 - 2 * s) * Cxx + wx * s * (1 - s) * slopeS(curvature_xx_) +
                       wy * t * (1 - t) * slopeS(curvature_yy_));
    dE_dst->col(1) = -(wx * s * (1 - s) * slopeT(curvature_xx_) + wy * (1 - 2 * t) * Cyy +
                       wy * t * (1 - t) * slopeT(curvature_yy_));
  }
  return -(wx * s * (1 - s) * Cxx + wy * t * (1 - t) * Cyy);
}

double TrackerCalibration::surveyMeanVariance(int i, int j, double s, double t,
                                              const Eigen::Matrix2d& J_inverse) const {
  if (grid_.readings.empty()) {
    return 0.0;
  }
  // The four means' errors C_k / n_k, independent, blended with the squared weights and passed
  // through the inverse map; per axis, the mean of the two variances.
  const Corners q = corners(i, j, s, t);
  Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
  for (int c = 0; c < 4; ++c) {
    M += q.w[c] * q.w[c] / grid_.readings[q.k[c]] * grid_.covariance[q.k[c]];
  }
  return 0.5 * (J_inverse * M * J_inverse.transpose()).trace();
}

double TrackerCalibration::nodeGain2(int i, int j, double s, double t) const {
  const Corners q = corners(i, j, s, t);
  if (options_.interpolation != TrackerInterpolation::kCurvatureCorrected) {
    return q.w[0] * q.w[0] + q.w[1] * q.w[1] + q.w[2] * q.w[2] + q.w[3] * q.w[3];
  }
  // The map at (s, t) is sum_k g_k m_k with scalar g_k over grid points i - 1 .. i + 2 and
  // j - 1 .. j + 2: the corners' bilinear weights, and E's blend of the corners' three-point
  // differences (secondDifferences: an end point takes its neighbour's).
  std::array<std::array<double, 4>, 4> g{};  // g[di][dj], grid point (i - 1 + di, j - 1 + dj)
  const std::array<int, 4> ci{i, i + 1, i, i + 1};
  const std::array<int, 4> cj{j, j, j + 1, j + 1};
  for (int c = 0; c < 4; ++c) {
    g[ci[c] - i + 1][cj[c] - j + 1] += q.w[c];
  }
  const double ax = grid_.xs[i + 1] - grid_.xs[i];
  const double ay = grid_.ys[j + 1] - grid_.ys[j];
  const double ex = -0.5 * ax * ax * s * (1 - s);
  const double ey = -0.5 * ay * ay * t * (1 - t);
  // Adds `scale` times the second difference of `axis` at index k, along that axis, to g.
  const auto addStencil = [&g](const std::vector<double>& axis, int k, double scale,
                               const auto& at) {
    const int n = static_cast<int>(axis.size());
    if (n < 3) {
      return;
    }
    const int m = std::clamp(k, 1, n - 2);
    const double h0 = axis[m] - axis[m - 1];
    const double h1 = axis[m + 1] - axis[m];
    at(g, m - 1) += scale * 2.0 / (h0 * (h0 + h1));
    at(g, m) -= scale * 2.0 / (h0 * h1);
    at(g, m + 1) += scale * 2.0 / (h1 * (h0 + h1));
  };
  for (int c = 0; c < 4; ++c) {
    const int jc = cj[c] - j + 1;
    const int ic = ci[c] - i + 1;
    addStencil(grid_.xs, ci[c], ex * q.w[c],
               [&](auto& gg, int k) -> double& { return gg[k - i + 1][jc]; });
    addStencil(grid_.ys, cj[c], ey * q.w[c],
               [&](auto& gg, int k) -> double& { return gg[ic][k - j + 1]; });
  }
  double sum = 0.0;
  for (const auto& column : g) {
    for (double v : column) {
      sum += v * v;
    }
  }
  return sum;
}

double TrackerCalibration::systematicStdAt(double s, double t) const {
  if (options_.residual_shape == ResidualShape::kUniform) {
    return systematic_std_m_;
  }
  return systematic_std_m_ * std::sqrt(interpolationShape2(s, t));
}

TrackerCalibration::CellSolution TrackerCalibration::invertCellMap(int i, int j,
                                                                   const Eigen::Vector2d& raw,
                                                                   double s, double t) const {
  const Eigen::Vector2d& m00 = m(i, j);
  const Eigen::Vector2d& m10 = m(i + 1, j);
  const Eigen::Vector2d& m01 = m(i, j + 1);
  const Eigen::Vector2d& m11 = m(i + 1, j + 1);
  // m(s, t) = m00 + s a + t b + s t c, the bilinear map of the cell.
  const Eigen::Vector2d a = m10 - m00;
  const Eigen::Vector2d b = m01 - m00;
  const Eigen::Vector2d c = m11 - m10 - m01 + m00;
  for (int iteration = 0; iteration < 20; ++iteration) {
    const Eigen::Vector2d r = m00 + s * a + t * b + s * t * c - raw;
    // Newton step J^-1 r by Cramer's rule, J = [a + t c, b + s c].
    const Eigen::Vector2d js = a + t * c;
    const Eigen::Vector2d jt = b + s * c;
    const double det = js.x() * jt.y() - jt.x() * js.y();
    if (!(det != 0.0)) {
      break;  // only far outside a convex cell; the caller's range test rejects the result
    }
    const double ds = (jt.y() * r.x() - jt.x() * r.y()) / det;
    const double dt = (js.x() * r.y() - js.y() * r.x()) / det;
    s -= ds;
    t -= dt;
    if (ds * ds + dt * dt < 1e-26) {
      break;
    }
  }
  Eigen::Matrix2d J;
  J.col(0) = a + t * c;
  J.col(1) = b + s * c;
  return CellSolution{s, t, J};
}

std::optional<TrackerCalibration::CellSolution> TrackerCalibration::solveInCell(
    int i, int j, const Eigen::Vector2d& raw) const {
  const CellSolution cell = invertCellMap(i, j, raw);
  constexpr double kEdge = 1e-9;  // a reading on a shared edge belongs to both cells
  if (!(cell.s >= -kEdge && cell.s <= 1.0 + kEdge && cell.t >= -kEdge && cell.t <= 1.0 + kEdge)) {
    return std::nullopt;
  }
  return cell;
}

int TrackerCalibration::guessCell(const Eigen::Vector2d& raw) const {
  const auto axisCell = [](const std::vector<double>& axis, double v) {
    const auto above = std::upper_bound(axis.begin() + 1, axis.end() - 1, v);
    return static_cast<int>(above - axis.begin()) - 1;
  };
  return axisCell(grid_.ys, raw.y()) * (grid_.nx() - 1) + axisCell(grid_.xs, raw.x());
}

std::optional<CorrectedFix> TrackerCalibration::correct(const Eigen::Vector2d& raw) const {
  if (!raw.allFinite()) {
    return std::nullopt;
  }
  const int cells_x = grid_.nx() - 1;
  // The mesh is the grid moved by a few centimetres: the true grid's cell holding the reading
  // is nearly always the measured one, so it is tried first and the others only if it fails.
  const int hint = guessCell(raw);
  for (int n = -1; n < static_cast<int>(boxes_.size()); ++n) {
    if (n == hint) {
      continue;  // tried first
    }
    const int k = n < 0 ? hint : n;
    const Eigen::Vector4d& box = boxes_[k];
    if (raw.x() < box(0) || raw.y() < box(1) || raw.x() > box(2) || raw.y() > box(3)) {
      continue;
    }
    const int i = k % cells_x;
    const int j = k / cells_x;
    const std::optional<CellSolution> found = solveInCell(i, j, raw);
    if (!found) {
      continue;
    }
    CellSolution cell = *found;
    if (options_.interpolation == TrackerInterpolation::kCurvatureCorrected) {
      // raw = Bilinear(p) + E(p); E is about a millimetre and nearly constant over one, so two
      // fixed-point steps converge. The solution may leave the cell by as much: the same
      // cell's map, continued, is what the neighbour's would give there.
      for (int iteration = 0; iteration < 2; ++iteration) {
        cell = invertCellMap(i, j, raw - interpolationError(i, j, cell.s, cell.t), cell.s, cell.t);
      }
    }
    const double hx = grid_.xs[i + 1] - grid_.xs[i];
    const double hy = grid_.ys[j + 1] - grid_.ys[j];
    CorrectedFix fix;
    fix.p_world = {grid_.xs[i] + cell.s * hx, grid_.ys[j] + cell.t * hy};
    // Jacobian of T^-1 at the reading: d(p)/d(s,t) * (d(m)/d(s,t))^-1, m = Bilinear + E.
    Eigen::Matrix2d dm_dst = cell.dm_dst;
    if (options_.interpolation == TrackerInterpolation::kCurvatureCorrected) {
      Eigen::Matrix2d dE_dst;
      interpolationError(i, j, cell.s, cell.t, &dE_dst);
      dm_dst += dE_dst;
    }
    const Eigen::Matrix2d J_inverse = Eigen::Vector2d(hx, hy).asDiagonal() * dm_dst.inverse();
    const double s = cell.s;
    const double t = cell.t;
    // The covariances are blended inside the cell: (s, t) may lie just outside it (kEdge, the
    // curvature steps), where a weight turns negative and the blend of PSD corners need not be.
    const Corners q = corners(i, j, std::clamp(s, 0.0, 1.0), std::clamp(t, 0.0, 1.0));
    const Eigen::Matrix2d C_measured = q.blend(grid_.covariance);
    fix.covariance = J_inverse * C_measured * J_inverse.transpose();
    fix.covariance = 0.5 * (fix.covariance + fix.covariance.transpose());
    const double shape_std = systematicStdAt(s, t);
    // A misplaced probe moved its grid point's reading by the field's Jacobian times the
    // placement error, which the inverse map takes back: the error is the placement itself.
    const double placement_variance =
        options_.placement_std_m > 0.0
            ? options_.placement_std_m * options_.placement_std_m * nodeGain2(i, j, s, t)
            : 0.0;
    fix.systematic_std_m = std::sqrt(
        shape_std * shape_std + surveyMeanVariance(i, j, s, t, J_inverse) + placement_variance);
    return fix;
  }
  return std::nullopt;
}

}  // namespace omniloc
